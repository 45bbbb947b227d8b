//! The command line's parser of the frame's flags, for the viewer's live settings
//! ([`avance::viewer::settings`]): the flags `render` and `bench` take, parsed and checked by
//! clap and [`FrameArgs::check`], so that a value the command line refuses is refused live with
//! the same message.

use std::collections::{BTreeMap, BTreeSet};

use clap::{CommandFactory, FromArgMatches, Parser};

use avance::error::Error;
use avance::frame::{Config, FrameParams};
use avance::viewer::settings::{FlagParser, FIXED};

use super::args::FrameArgs;

#[derive(Parser)]
#[command(args_override_self = true)]
struct Frame {
    #[command(flatten)]
    frame: FrameArgs,
}

/// The frame's flags as `avance render` parses them.
pub struct CommandLine;

impl FlagParser for CommandLine {
    fn known(&self) -> BTreeSet<String> {
        Frame::command()
            .get_arguments()
            .filter_map(|a| Some(a.get_long()?.to_string()))
            .collect()
    }

    fn parse(&self, argv: &[String]) -> avance::error::Result<(Config, FrameParams)> {
        let frame = parse_frame(argv).map_err(|e| Error::InvalidArgument(format!("{e:#}")))?;
        Ok((frame.config(), frame.params()))
    }
}

/// The frame `argv` gives, checked as the command line is.
fn parse_frame(argv: &[String]) -> anyhow::Result<FrameArgs> {
    let matches = Frame::command()
        .try_get_matches_from(argv)
        .map_err(|e| anyhow::anyhow!("{}", e.render().to_string().trim()))?;
    let frame = Frame::from_arg_matches(&matches)
        .map_err(|e| anyhow::anyhow!("{}", e.render().to_string().trim()))?
        .frame;
    frame.check()?;
    Ok(frame)
}

/// The frame's flags given on the command line (`matches` of the `view` subcommand), by long
/// name; the window's own ([`FIXED`]) left out.
pub fn given(matches: &clap::ArgMatches) -> BTreeMap<String, Vec<String>> {
    let mut flags = BTreeMap::new();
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
        // A switch (`--receiver-plane`) is given bare; its "true" is clap's, not the user's.
        let values: Vec<String> = match arg.get_action() {
            clap::ArgAction::SetTrue => Vec::new(),
            _ => matches
                .get_raw(id)
                .map(|raw| raw.map(|v| v.to_string_lossy().into_owned()).collect())
                .unwrap_or_default(),
        };
        flags.insert(long.to_string(), values);
    }
    flags
}

#[cfg(test)]
mod tests {
    use std::rc::Rc;

    use avance::viewer::settings::Settings;

    use super::*;

    fn settings() -> Settings {
        Settings::new(Rc::new(CommandLine))
    }

    #[test]
    fn flags_parse_as_the_command_line_and_the_last_one_wins() {
        let mut s = settings();
        s.set("ssao", &[]).unwrap();
        s.set("bloom", &["course"]).unwrap();
        s.set("shadow-bias", &["-2,1.5"]).unwrap();
        let (config, _) = s.parse(160, 90).unwrap();
        assert!(config.ssao.is_some());
        assert_eq!(config.width, 160);
        s.set("bloom", &["off"]).unwrap();
        assert!(s.parse(160, 90).unwrap().0.bloom.is_none());
        s.unset("ssao");
        assert!(s.parse(160, 90).unwrap().0.ssao.is_none());
        assert_eq!(s.command_line(), "--bloom=off --shadow-bias=-2,1.5");
    }

    #[test]
    fn what_the_command_line_refuses_is_refused_with_its_message() {
        let mut s = settings();
        assert!(s.set("sparkles", &["on"]).is_err());
        assert!(s.set("width", &["10"]).is_err(), "the size is the window's");
        s.set("bloom", &["sideways"]).unwrap();
        let e = s.parse(160, 90).unwrap_err().to_string();
        assert!(e.contains("sideways"), "{e}");
    }
}
