//! The viewer's scripts (`avance view --script FILE`): a session replayed without a person. One
//! action a line:
//!
//! ```text
//! # comments and blank lines are skipped
//! WHEN ACTION [ARGS…]
//! ```
//!
//! WHEN is a presented-frame number (`12`: before the 12th frame is drawn, counting from 0) or
//! a time since the first frame (`1.5s`). Actions, run in file order at their time:
//!
//! | action | what it does |
//! | --- | --- |
//! | `set FLAG [VALUE…]` | a frame flag as on the command line (`set ssao`, `set bloom course`, `set exposure 2`) |
//! | `unset FLAG` | the flag back to its default |
//! | `orbit YAW PITCH` | turn the camera around its target, degrees |
//! | `pan X Y` | move it in the view plane, fractions of the half height |
//! | `zoom FACTOR` | scale its distance (< 1 comes closer) |
//! | `camera reset` / `camera next` | the file's (or default) camera / the file's next camera |
//! | `present-mode MODE` | fifo, fifo-relaxed, mailbox, immediate |
//! | `images N` | swapchain images to ask for (the driver may give more) |
//! | `overlay on` / `overlay off` | show or hide the overlay |
//! | `screenshot [FILE.png]` | the display image as shown (PNG) and the HDR image (EXR beside it); without a name, `avance-NNNN` in `--screenshot-dir` |
//! | `quit` | close the window |

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::vk::swapchain::PresentMode;

#[derive(Clone, Debug, PartialEq)]
pub enum When {
    Frame(u64),
    Seconds(f64),
}

#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    Set(String, Vec<String>),
    Unset(String),
    Orbit(f32, f32),
    Pan(f32, f32),
    Zoom(f32),
    ResetCamera,
    NextCamera,
    PresentMode(PresentMode),
    /// Swapchain images to ask for (the driver may give more).
    Images(u32),
    Overlay(bool),
    Screenshot(PathBuf),
    Quit,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    pub when: When,
    pub action: Action,
    /// Where it came from, for messages: `FILE:LINE`.
    pub origin: String,
}

fn number(word: &str, what: &str) -> Result<f32, String> {
    word.parse::<f32>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("{what} '{word}' is not a finite number"))
}

fn parse_line(line: &str) -> Result<Option<(When, Action)>, String> {
    let line = line.split('#').next().unwrap_or("").trim();
    if line.is_empty() {
        return Ok(None);
    }
    let words: Vec<&str> = line.split_whitespace().collect();
    let when = parse_when(words[0])?;
    let Some(&verb) = words.get(1) else {
        return Err("a time without an action".into());
    };
    let action = parse_action(verb, &words[2..])?;
    Ok(Some((when, action)))
}

/// A step's time: a frame number (`12`) or seconds since the first frame (`1.5s`).
fn parse_when(word: &str) -> Result<When, String> {
    Ok(match word.strip_suffix('s') {
        Some(s) => When::Seconds(
            s.parse::<f64>()
                .ok()
                .filter(|t| t.is_finite() && *t >= 0.0)
                .ok_or_else(|| format!("'{word}' is not a time (e.g. 1.5s)"))?,
        ),
        None => When::Frame(
            word.parse::<u64>()
                .map_err(|_| format!("'{word}' is neither a frame number nor a time (12, 1.5s)"))?,
        ),
    })
}

/// The action `verb ARGS…` names, by family: the frame's flags, the camera, the swapchain, the
/// window.
fn parse_action(verb: &str, args: &[&str]) -> Result<Action, String> {
    match verb {
        "set" | "unset" => flag_action(verb, args),
        "orbit" | "pan" | "zoom" | "camera" => camera_action(verb, args),
        "present-mode" | "images" => swapchain_action(verb, args),
        "overlay" | "screenshot" | "quit" => window_action(verb, args),
        other => Err(format!(
            "unknown action '{other}' (set, unset, orbit, pan, zoom, camera, present-mode, \
             images, overlay, screenshot, quit)"
        )),
    }
}

/// Refused unless `verb` was given exactly `n` arguments.
fn want(verb: &str, args: &[&str], n: usize) -> Result<(), String> {
    match args.len() == n {
        true => Ok(()),
        false => Err(format!(
            "{verb} takes {n} argument(s), found {}",
            args.len()
        )),
    }
}

/// `set FLAG [VALUE…]`, `unset FLAG`.
fn flag_action(verb: &str, args: &[&str]) -> Result<Action, String> {
    if verb == "unset" {
        want(verb, args, 1)?;
        return Ok(Action::Unset(args[0].trim_start_matches("--").to_string()));
    }
    let Some((flag, values)) = args.split_first() else {
        return Err("set takes a flag (e.g. set ssao-radius 0.8)".into());
    };
    Ok(Action::Set(
        flag.trim_start_matches("--").to_string(),
        values.iter().map(|v| v.to_string()).collect(),
    ))
}

/// `orbit YAW PITCH`, `pan X Y`, `zoom FACTOR`, `camera reset|next`.
fn camera_action(verb: &str, args: &[&str]) -> Result<Action, String> {
    match verb {
        "orbit" => {
            want(verb, args, 2)?;
            Ok(Action::Orbit(
                number(args[0], "yaw")?,
                number(args[1], "pitch")?,
            ))
        }
        "pan" => {
            want(verb, args, 2)?;
            Ok(Action::Pan(number(args[0], "x")?, number(args[1], "y")?))
        }
        "zoom" => {
            want(verb, args, 1)?;
            let f = number(args[0], "factor")?;
            if f <= 0.0 {
                return Err(format!("zoom factor {f} must be positive"));
            }
            Ok(Action::Zoom(f))
        }
        _ => {
            want(verb, args, 1)?;
            match args[0] {
                "reset" => Ok(Action::ResetCamera),
                "next" => Ok(Action::NextCamera),
                other => Err(format!("camera {other}: expected reset or next")),
            }
        }
    }
}

/// `present-mode MODE`, `images N`.
fn swapchain_action(verb: &str, args: &[&str]) -> Result<Action, String> {
    want(verb, args, 1)?;
    if verb == "images" {
        return match args[0].parse::<u32>() {
            Ok(n) if (1..=16).contains(&n) => Ok(Action::Images(n)),
            _ => Err(format!(
                "images '{}': expected a count from 1 to 16",
                args[0]
            )),
        };
    }
    let mode = PresentMode::ALL
        .iter()
        .find(|m| m.name() == args[0])
        .ok_or_else(|| {
            format!(
                "present mode '{}': expected fifo, fifo-relaxed, mailbox or immediate",
                args[0]
            )
        })?;
    Ok(Action::PresentMode(*mode))
}

/// `overlay on|off`, `screenshot [FILE]`, `quit`.
fn window_action(verb: &str, args: &[&str]) -> Result<Action, String> {
    match verb {
        "overlay" => {
            want(verb, args, 1)?;
            match args[0] {
                "on" => Ok(Action::Overlay(true)),
                "off" => Ok(Action::Overlay(false)),
                other => Err(format!("overlay {other}: expected on or off")),
            }
        }
        "screenshot" => match args {
            [] => Ok(Action::Screenshot(PathBuf::new())),
            [file] => Ok(Action::Screenshot(PathBuf::from(file))),
            _ => Err(format!(
                "screenshot takes a file or nothing, found {}",
                args.len()
            )),
        },
        _ => {
            want(verb, args, 0)?;
            Ok(Action::Quit)
        }
    }
}

/// The steps of `text` (named `origin` in messages), in file order.
pub fn parse(text: &str, origin: &str) -> Result<Vec<Step>> {
    let mut steps = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let at = format!("{origin}:{}", i + 1);
        match parse_line(line) {
            Ok(Some((when, action))) => steps.push(Step {
                when,
                action,
                origin: at,
            }),
            Ok(None) => {}
            Err(e) => return Err(Error::InvalidArgument(format!("{at}: {e}"))),
        }
    }
    Ok(steps)
}

pub fn load(path: &Path) -> Result<Vec<Step>> {
    let text = crate::input::read_text(path, "viewer script")
        .map_err(|e| Error::InvalidArgument(format!("the script {e}")))?;
    parse(&text, &path.display().to_string())
}

/// Which steps are due before frame `frame`, `seconds` after the first: those not run yet whose
/// time has come, in file order (a step waits for every earlier one).
pub fn due(steps: &[Step], next: &mut usize, frame: u64, seconds: f64) -> Vec<Step> {
    let mut out = Vec::new();
    while let Some(step) = steps.get(*next) {
        let ready = match step.when {
            When::Frame(f) => frame >= f,
            When::Seconds(t) => seconds >= t,
        };
        if !ready {
            break;
        }
        out.push(step.clone());
        *next += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_action_parses_and_comments_are_skipped() {
        let text = "# a session\n\n0 set ssao\n2 set bloom course # inline\n3 unset --bloom\n\
                    4 orbit 30 -10\n5 pan 0.5 0\n6 zoom 0.8\n7 camera reset\n8 camera next\n\
                    9 present-mode mailbox\n10 overlay off\n1.5s screenshot out/a.png\n12 quit\n\
                    13 images 2\n";
        let steps = parse(text, "s").unwrap();
        let actions: Vec<&Action> = steps.iter().map(|s| &s.action).collect();
        assert_eq!(steps.len(), 13);
        assert_eq!(actions[12], &Action::Images(2));
        assert_eq!(actions[0], &Action::Set("ssao".into(), vec![]));
        assert_eq!(
            actions[1],
            &Action::Set("bloom".into(), vec!["course".into()])
        );
        assert_eq!(actions[2], &Action::Unset("bloom".into()));
        assert_eq!(actions[3], &Action::Orbit(30.0, -10.0));
        assert_eq!(actions[8], &Action::PresentMode(PresentMode::Mailbox));
        assert_eq!(steps[10].when, When::Seconds(1.5));
        assert_eq!(steps[10].origin, "s:13");
    }

    #[test]
    fn a_bad_line_is_an_error_naming_its_place() {
        for (line, expected) in [
            ("x set ssao", "neither a frame number"),
            ("3", "without an action"),
            ("3 fly away", "unknown action 'fly'"),
            ("3 orbit 10", "orbit takes 2"),
            ("3 zoom -1", "must be positive"),
            ("3 zoom nan", "not a finite number"),
            ("3 present-mode warp", "present mode 'warp'"),
            ("-1s quit", "not a time"),
        ] {
            let e = parse(&format!("# ok\n{line}\n"), "f.txt")
                .unwrap_err()
                .to_string();
            assert!(
                e.starts_with("f.txt:2: ") && e.contains(expected),
                "{line}: {e}"
            );
        }
    }

    #[test]
    fn steps_run_in_file_order_when_due() {
        let steps = parse("2 quit\n1 overlay off\n0.5s zoom 2\n", "s").unwrap();
        let mut next = 0;
        assert!(
            due(&steps, &mut next, 1, 10.0).is_empty(),
            "the first waits for frame 2"
        );
        assert_eq!(due(&steps, &mut next, 2, 0.0).len(), 2);
        assert!(due(&steps, &mut next, 3, 0.1).is_empty());
        assert_eq!(due(&steps, &mut next, 4, 0.5).len(), 1);
        assert_eq!(next, 3);
    }
}
