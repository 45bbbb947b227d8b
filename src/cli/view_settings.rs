//! What the viewer renders, kept as the command line that would render it: the frame's flags
//! (`--ssao`, `--bloom course`, `--exposure 2`…, the flags `render` and `bench` take) by name.
//! The overlay's widgets and a script's `set` lines edit these flags; each change is parsed with
//! the same parser and checks as the command line, so a value the command line refuses is
//! refused here with the same message, and the overlay can show the flags that reproduce the
//! frame offline (`avance render FLAGS`).

use std::collections::BTreeMap;

use clap::{CommandFactory, FromArgMatches, Parser};

use super::args::FrameArgs;

/// Flags that belong to the window or the scene, not to the frame: not editable live.
const FIXED: &[&str] = &["scene", "width", "height"];

#[derive(Parser)]
#[command(args_override_self = true)]
struct Frame {
    #[command(flatten)]
    frame: FrameArgs,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Settings {
    /// Long flag name (without `--`) → its values (empty: a bare flag).
    flags: BTreeMap<String, Vec<String>>,
}

/// The frame's flags clap knows, by long name.
fn known() -> std::collections::BTreeSet<String> {
    Frame::command()
        .get_arguments()
        .filter_map(|a| Some(a.get_long()?.to_string()))
        .collect()
}

impl Settings {
    /// The frame's flags given on the command line (`matches` of the `view` subcommand).
    pub fn from_matches(matches: &clap::ArgMatches) -> Settings {
        let mut settings = Settings::default();
        let command = Frame::command();
        for arg in command.get_arguments() {
            let (id, Some(long)) = (arg.get_id().as_str(), arg.get_long()) else {
                continue;
            };
            if FIXED.contains(&long)
                || matches.value_source(id) != Some(clap::parser::ValueSource::CommandLine)
            {
                continue;
            }
            // A switch (`--god-rays`) is given bare; its "true" is clap's, not the user's.
            let values: Vec<String> = match arg.get_action() {
                clap::ArgAction::SetTrue => Vec::new(),
                _ => matches
                    .get_raw(id)
                    .map(|raw| raw.map(|v| v.to_string_lossy().into_owned()).collect())
                    .unwrap_or_default(),
            };
            settings.flags.insert(long.to_string(), values);
        }
        settings
    }

    /// Sets `--flag values…` (replacing what it had); refused when the frame has no such flag,
    /// or it is fixed for the window's life.
    pub fn set(&mut self, flag: &str, values: &[&str]) -> anyhow::Result<()> {
        let flag = flag.trim_start_matches("--");
        anyhow::ensure!(
            !FIXED.contains(&flag),
            "--{flag} is fixed for the window's life (restart the viewer to change it)"
        );
        anyhow::ensure!(
            known().contains(flag),
            "--{flag}: the frame has no such flag (`avance render --help` lists them)"
        );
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
    pub fn parse(&self, width: u32, height: u32) -> anyhow::Result<FrameArgs> {
        let mut argv = vec![
            "avance".to_string(),
            format!("--width={width}"),
            format!("--height={height}"),
        ];
        argv.extend(self.argv());
        let matches = Frame::command()
            .try_get_matches_from(&argv)
            .map_err(|e| anyhow::anyhow!("{}", e.render().to_string().trim()))?;
        let frame = Frame::from_arg_matches(&matches)
            .map_err(|e| anyhow::anyhow!("{}", e.render().to_string().trim()))?
            .frame;
        frame.check()?;
        Ok(frame)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_parse_as_the_command_line_and_the_last_one_wins() {
        let mut s = Settings::default();
        s.set("ssao", &[]).unwrap();
        s.set("bloom", &["course"]).unwrap();
        s.set("shadow-bias", &["-2,1.5"]).unwrap();
        let frame = s.parse(160, 90).unwrap();
        assert!(frame.ssao.config().is_some());
        assert_eq!(frame.scene.width, 160);
        s.set("bloom", &["off"]).unwrap();
        assert!(s.parse(160, 90).unwrap().bloom.config().is_none());
        s.unset("ssao");
        assert!(s.parse(160, 90).unwrap().ssao.config().is_none());
        assert_eq!(s.command_line(), "--bloom=off --shadow-bias=-2,1.5");
    }

    #[test]
    fn what_the_command_line_refuses_is_refused_with_its_message() {
        let mut s = Settings::default();
        assert!(s.set("sparkles", &["on"]).is_err());
        assert!(s.set("width", &["10"]).is_err(), "the size is the window's");
        s.set("bloom", &["sideways"]).unwrap();
        let e = s.parse(160, 90).unwrap_err().to_string();
        assert!(e.contains("sideways"), "{e}");
    }
}
