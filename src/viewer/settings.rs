//! What the viewer renders, kept as the command line that would render it: the frame's flags
//! (`--ssao`, `--bloom course`, `--exposure 2`…, the flags `render` and `bench` take) by name.
//! The overlay's widgets and a script's `set` lines edit these flags; each change is parsed with
//! the same parser and checks as the command line, so a value the command line refuses is
//! refused here with the same message, and the overlay can show the flags that reproduce the
//! frame offline (`avance render FLAGS`).
//!
//! The parser is the binary's (clap, in `src/cli/`): the library has none, so it is given as a
//! [`FlagParser`].

use std::collections::{BTreeMap, BTreeSet};
use std::rc::Rc;

use crate::error::{Error, Result};
use crate::frame::{Config, FrameParams};

/// Flags that belong to the window or the scene, not to the frame: not editable live.
pub const FIXED: &[&str] = &["scene", "width", "height"];

/// The command line's parser of the frame's flags, which the binary implements.
pub trait FlagParser {
    /// The long names (without `--`) of the frame's flags.
    fn known(&self) -> BTreeSet<String>;

    /// The frame `argv` describes (`argv[0]` the program's name, then the flags), checked as the
    /// command line is; a refusal is [`Error::InvalidArgument`] with the command line's message.
    fn parse(&self, argv: &[String]) -> Result<(Config, FrameParams)>;
}

/// The frame's flags as edited live. Two settings are equal when their flags are.
#[derive(Clone)]
pub struct Settings {
    /// Long flag name (without `--`) → its values (empty: a bare flag).
    flags: BTreeMap<String, Vec<String>>,
    parser: Rc<dyn FlagParser>,
}

impl PartialEq for Settings {
    fn eq(&self, other: &Settings) -> bool {
        self.flags == other.flags
    }
}

impl Settings {
    /// No flag given: the frame's defaults.
    pub fn new(parser: Rc<dyn FlagParser>) -> Settings {
        Settings::given(parser, BTreeMap::new())
    }

    /// The flags the command line was given (long name → values; a switch has none), which its
    /// parser has accepted.
    pub fn given(parser: Rc<dyn FlagParser>, flags: BTreeMap<String, Vec<String>>) -> Settings {
        Settings { flags, parser }
    }

    /// Sets `--flag values…` (replacing what it had); refused when the frame has no such flag,
    /// or it is fixed for the window's life.
    pub fn set(&mut self, flag: &str, values: &[&str]) -> Result<()> {
        let flag = flag.trim_start_matches("--");
        if FIXED.contains(&flag) {
            return Err(Error::InvalidArgument(format!(
                "--{flag} is fixed for the window's life (restart the viewer to change it)"
            )));
        }
        if !self.parser.known().contains(flag) {
            return Err(Error::InvalidArgument(format!(
                "--{flag}: the frame has no such flag (`avance render --help` lists them)"
            )));
        }
        self.flags.insert(
            flag.to_string(),
            values.iter().map(|v| v.to_string()).collect(),
        );
        Ok(())
    }

    /// Back to the flag's default.
    pub fn unset(&mut self, flag: &str) {
        self.flags.remove(flag.trim_start_matches("--"));
    }

    pub fn argv(&self) -> Vec<String> {
        let mut argv = Vec::new();
        for (flag, values) in &self.flags {
            match values.as_slice() {
                [] => argv.push(format!("--{flag}")),
                // `--flag=value`: a value that starts with '-' (a negative bias) stays a value.
                [one] => argv.push(format!("--{flag}={one}")),
                many => {
                    argv.push(format!("--{flag}"));
                    argv.extend(many.iter().cloned());
                }
            }
        }
        argv
    }

    /// The flags as one line, for the overlay and for `avance render`.
    pub fn command_line(&self) -> String {
        self.argv().join(" ")
    }

    /// The frame these flags give (with the view's size), checked as the command line is.
    pub fn parse(&self, width: u32, height: u32) -> Result<(Config, FrameParams)> {
        let mut argv = vec![
            "avance".to_string(),
            format!("--width={width}"),
            format!("--height={height}"),
        ];
        argv.extend(self.argv());
        self.parser.parse(&argv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A parser that knows two flags and accepts whatever they are given.
    struct TwoFlags;

    impl FlagParser for TwoFlags {
        fn known(&self) -> BTreeSet<String> {
            ["ssao", "shadow-bias"]
                .iter()
                .map(|f| f.to_string())
                .collect()
        }

        fn parse(&self, _argv: &[String]) -> Result<(Config, FrameParams)> {
            Ok((Config::default(), FrameParams::default()))
        }
    }

    #[test]
    fn a_value_is_written_so_that_a_leading_minus_stays_a_value() {
        let mut s = Settings::new(Rc::new(TwoFlags));
        s.set("--ssao", &[]).unwrap();
        s.set("shadow-bias", &["-2,1.5"]).unwrap();
        assert_eq!(s.command_line(), "--shadow-bias=-2,1.5 --ssao");
        assert!(s.set("width", &["10"]).is_err(), "the size is the window's");
        assert!(s.set("sparkles", &["on"]).is_err());
        let before = s.clone();
        s.unset("--ssao");
        assert!(s != before);
        assert_eq!(s.command_line(), "--shadow-bias=-2,1.5");
    }
}
