//! The file's buffers and the bytes behind its URIs: the GLB binary chunk, base64 `data:` URIs,
//! and files relative to the glTF file (percent-decoded, each under its kind's size limit).

use std::path::Path;

use base64::Engine as _;

use crate::error::{Error, Result};
use crate::input;

/// Every buffer of the file, each checked to hold the bytes it declares.
pub(super) fn load_buffers(
    document: &gltf::Document,
    blob: Option<&[u8]>,
    base: &Path,
    path: &Path,
) -> Result<Vec<Vec<u8>>> {
    let mut buffers = Vec::new();
    for buffer in document.buffers() {
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob
                .ok_or_else(|| Error::Scene {
                    path: path.to_path_buf(),
                    message: format!(
                        "buffer {} refers to the GLB binary chunk, which is missing",
                        buffer.index()
                    ),
                })?
                .to_vec(),
            gltf::buffer::Source::Uri(uri) => read_uri(uri, base, path, UriKind::Buffer)?,
        };
        if data.len() < buffer.length() {
            return Err(Error::Scene {
                path: path.to_path_buf(),
                message: format!(
                    "buffer {} declares {} bytes but its data has {}",
                    buffer.index(),
                    buffer.length(),
                    data.len()
                ),
            });
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// What a URI of the file holds, for its file's size limit.
#[derive(Clone, Copy)]
pub(super) enum UriKind {
    Buffer,
    Image,
}

/// Reads a `data:` URI or a file relative to the glTF file (a regular file under its kind's
/// size limit, [`input::read_file`]).
pub(super) fn read_uri(uri: &str, base: &Path, path: &Path, kind: UriKind) -> Result<Vec<u8>> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (header, payload) = rest.split_once(',').unwrap_or(("", rest));
        if !header.ends_with(";base64") {
            return Err(Error::Scene {
                path: path.to_path_buf(),
                message: "a data URI that is not base64 is not supported".into(),
            });
        }
        return base64::engine::general_purpose::STANDARD
            .decode(payload)
            .map_err(|e| Error::Scene {
                path: path.to_path_buf(),
                message: format!("bad base64 in a data URI: {e}"),
            });
    }
    let file = base.join(percent_decode(uri));
    match kind {
        UriKind::Buffer => input::read_file(&file, "buffer", input::MAX_SCENE_FILE_BYTES),
        UriKind::Image => input::read_file(&file, "image", input::MAX_IMAGE_FILE_BYTES),
    }
}

/// A URI with its `%XX` escapes decoded (a file name with spaces, say).
pub(super) fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = bytes
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok())
            .and_then(|h| u8::from_str_radix(h, 16).ok());
        match (bytes[i], hex) {
            (b'%', Some(value)) => {
                out.push(value);
                i += 3;
            }
            (byte, _) => {
                out.push(byte);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}
