//! Reading the files a user names: scenes and the buffers and images they refer to, camera
//! paths, viewer scripts, images to colourise. Only regular files are read, and each kind has a
//! size limit checked before the first byte is read, so `/dev/zero`, a pipe, a directory or a
//! runaway file is an error naming the file and the limit instead of a read that never ends.

use std::io::Read as _;
use std::path::Path;

use crate::error::{Error, Result};

/// A `.gltf` or `.glb` file, or one external buffer: 2 GiB. A `.glb` cannot exceed 4 GiB (its
/// header's length is 32 bits); scenes that need more than half of that belong on a streaming
/// loader, not in a study renderer.
pub const MAX_SCENE_FILE_BYTES: u64 = 2 << 30;
/// One encoded image file a scene refers to: 1 GiB (a 16384² RGBA8 PNG stored without
/// compression is 1 GiB; the decoded size has its own budget, [`crate::scene::gltf::MAX_TEXTURE_BYTES`]).
pub const MAX_IMAGE_FILE_BYTES: u64 = 1 << 30;
/// A text file: a camera path, a viewer script: 16 MiB.
pub const MAX_TEXT_FILE_BYTES: u64 = 16 << 20;

/// The bytes of `path`, a regular file of at most `limit` bytes; `what` names it in the error
/// ("scene", "buffer", "image", …).
pub fn read_file(path: &Path, what: &str, limit: u64) -> Result<Vec<u8>> {
    let fail = |message: String| Error::Input {
        path: path.to_path_buf(),
        message,
    };
    let io = |source: std::io::Error| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    // Opened without blocking (a FIFO would otherwise wait for a writer), then looked at through
    // the open file itself, so that what is checked is what is read.
    use std::os::unix::fs::OpenOptionsExt as _;
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(io)?;
    let metadata = file.metadata().map_err(io)?;
    if !metadata.is_file() {
        return Err(fail(format!(
            "is not a regular file ({}): give the path of a {what} file",
            kind_of(&metadata)
        )));
    }
    check_size(metadata.len(), what, limit).map_err(fail)?;
    // Read at most one byte past the limit: a file that grows while it is read stops there.
    let mut bytes = Vec::with_capacity(metadata.len() as usize);
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    check_size(bytes.len() as u64, what, limit).map_err(fail)?;
    Ok(bytes)
}

/// [`read_file`] for UTF-8 text.
pub fn read_text(path: &Path, what: &str) -> Result<String> {
    let bytes = read_file(path, what, MAX_TEXT_FILE_BYTES)?;
    String::from_utf8(bytes).map_err(|e| Error::Input {
        path: path.to_path_buf(),
        message: format!("is not UTF-8 text ({e}): a {what} file is text"),
    })
}

fn check_size(len: u64, what: &str, limit: u64) -> std::result::Result<(), String> {
    if len > limit {
        // In bytes where the rounded sizes would read the same.
        let (size, most) = match human_bytes(len) == human_bytes(limit) {
            true => (
                format!("{len} bytes"),
                format!("{limit} bytes ({})", human_bytes(limit)),
            ),
            false => (human_bytes(len), human_bytes(limit)),
        };
        return Err(format!(
            "is {size}, over the {most} a {what} file may have: refused before reading it"
        ));
    }
    Ok(())
}

fn kind_of(metadata: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt as _;
    let t = metadata.file_type();
    if t.is_dir() {
        "a directory"
    } else if t.is_char_device() || t.is_block_device() {
        "a device"
    } else if t.is_fifo() {
        "a pipe"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a file"
    }
}

/// `n` bytes in the largest binary unit that keeps it at 1 or more.
pub fn human_bytes(n: u64) -> String {
    const UNITS: [&str; 4] = ["KiB", "MiB", "GiB", "TiB"];
    if n < 1024 {
        return format!("{n} bytes");
    }
    let mut value = n as f64 / 1024.0;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < UNITS.len() {
        value /= 1024.0;
        unit += 1;
    }
    let text = format!("{value:.1}");
    format!("{} {}", text.trim_end_matches(".0"), UNITS[unit])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn human_bytes_picks_the_unit() {
        assert_eq!(human_bytes(512), "512 bytes");
        assert_eq!(human_bytes(2 << 30), "2 GiB");
        assert_eq!(human_bytes((2 << 30) + (1 << 29)), "2.5 GiB");
        assert_eq!(human_bytes(16 << 20), "16 MiB");
    }

    #[test]
    fn devices_and_directories_are_refused_before_reading() {
        for path in ["/dev/zero", "/tmp"] {
            let e = read_file(Path::new(path), "scene", MAX_SCENE_FILE_BYTES).unwrap_err();
            let text = e.to_string();
            assert!(text.starts_with(path), "{text}");
            assert!(text.contains("not a regular file"), "{text}");
        }
    }

    #[test]
    fn a_file_over_the_limit_is_refused_and_one_at_it_is_read() {
        let dir = std::env::temp_dir().join(format!("avance-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("f.bin");
        std::fs::write(&path, [7u8; 100]).unwrap();
        assert_eq!(read_file(&path, "buffer", 100).unwrap().len(), 100);
        let text = read_file(&path, "buffer", 99).unwrap_err().to_string();
        assert!(
            text.contains("100 bytes, over the 99 bytes a buffer file may have"),
            "{text}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
