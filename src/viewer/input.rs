//! The person's keys and mouse, as the viewer reads them: a drag orbits or pans the camera, the
//! wheel zooms, and each key is one of the script's actions ([`super::script::Action`]), so that
//! a key does exactly what the same script line does.

use std::path::PathBuf;

use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::ActiveEventLoop;
use winit::keyboard::{Key, NamedKey};

use crate::error::Result;
use crate::frame::Toon;
use crate::vk::swapchain::PresentMode;

use super::app::App;
use super::script::Action;

/// Degrees the arrow keys turn the camera, and the fraction of the half height they pan it.
const KEY_TURN_DEGREES: f32 = 5.0;
const KEY_PAN: f32 = 0.05;
/// The distance's factor of one zoom step (a key or a wheel notch): closer by a tenth.
const KEY_ZOOM: f32 = 0.9;

impl App<'_> {
    /// The person's keys and mouse (what the overlay did not take).
    /// `taken`: the overlay used the event; the buttons, modifiers and cursor are still followed
    /// (a release over the panel ends a drag), but nothing moves.
    pub(super) fn input(
        &mut self,
        event_loop: &ActiveEventLoop,
        event: &WindowEvent,
        taken: bool,
    ) -> Result<()> {
        match event {
            WindowEvent::ModifiersChanged(m) => self.mouse.shift = m.state().shift_key(),
            WindowEvent::MouseInput { state, button, .. } => {
                // A press on the panel starts no drag.
                let down = *state == ElementState::Pressed && !taken;
                match button {
                    MouseButton::Left => self.mouse.left = down,
                    MouseButton::Right | MouseButton::Middle => self.mouse.right = down,
                    _ => {}
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.cursor_moved((position.x, position.y), taken)
            }
            WindowEvent::CursorLeft { .. } => self.mouse.at = None,
            WindowEvent::MouseWheel { delta, .. } if !taken => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => *y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.orbit().zoom(KEY_ZOOM.powf(steps));
            }
            WindowEvent::KeyboardInput { event, .. }
                if event.state == ElementState::Pressed && !taken =>
            {
                let Some(action) = self.key_action(&event.logical_key) else {
                    return Ok(());
                };
                if !self.act(action, "a key")? {
                    event_loop.exit();
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// A drag: the left button orbits, the right one (or shift) pans.
    fn cursor_moved(&mut self, at: (f64, f64), taken: bool) {
        let (Some(was), false) = (self.mouse.at.replace(at), taken) else {
            return;
        };
        let (dx, dy) = ((at.0 - was.0) as f32, (at.1 - was.1) as f32);
        let h = self.state.as_ref().unwrap().extent().1.max(1) as f32;
        let panning = self.mouse.right || (self.mouse.left && self.mouse.shift);
        if panning {
            // A drag across the window's height moves by two half heights.
            self.orbit().pan(-2.0 * dx / h, 2.0 * dy / h);
        } else if self.mouse.left {
            // A drag across the window's height turns half a turn.
            let k = std::f32::consts::PI / h;
            self.orbit().rotate(-dx * k, dy * k);
        }
    }

    /// The action of a pressed key (None: a key that does nothing).
    fn key_action(&self, key: &Key) -> Option<Action> {
        let turn = KEY_TURN_DEGREES.to_radians();
        let shift = self.mouse.shift;
        Some(match key {
            Key::Named(NamedKey::Escape) => Action::Quit,
            Key::Named(NamedKey::F1) => Action::Overlay(!self.overlay_on),
            Key::Named(NamedKey::ArrowLeft) if shift => Action::Pan(-KEY_PAN, 0.0),
            Key::Named(NamedKey::ArrowRight) if shift => Action::Pan(KEY_PAN, 0.0),
            Key::Named(NamedKey::ArrowUp) if shift => Action::Pan(0.0, KEY_PAN),
            Key::Named(NamedKey::ArrowDown) if shift => Action::Pan(0.0, -KEY_PAN),
            Key::Named(NamedKey::ArrowLeft) => Action::Orbit(turn.to_degrees(), 0.0),
            Key::Named(NamedKey::ArrowRight) => Action::Orbit(-turn.to_degrees(), 0.0),
            Key::Named(NamedKey::ArrowUp) => Action::Orbit(0.0, turn.to_degrees()),
            Key::Named(NamedKey::ArrowDown) => Action::Orbit(0.0, -turn.to_degrees()),
            Key::Character(c) => return self.character_action(c.as_str()),
            _ => return None,
        })
    }

    /// The action of a letter or sign key.
    fn character_action(&self, c: &str) -> Option<Action> {
        Some(match c {
            "p" => {
                let state = self.state.as_ref().unwrap();
                let i = PresentMode::ALL
                    .iter()
                    .position(|m| *m == state.present_mode)
                    .unwrap_or(0);
                Action::PresentMode(PresentMode::ALL[(i + 1) % PresentMode::ALL.len()])
            }
            "t" => {
                let renderer = self.state.as_ref().unwrap().renderer.as_ref().unwrap();
                let next = if renderer.params.toon == Toon::Off {
                    "course"
                } else {
                    "off"
                };
                Action::Set("toon".into(), vec![next.into()])
            }
            "s" | "S" => Action::Screenshot(PathBuf::new()),
            "r" | "R" => Action::ResetCamera,
            "c" | "C" => Action::NextCamera,
            "+" | "=" => Action::Zoom(KEY_ZOOM),
            "-" | "_" => Action::Zoom(1.0 / KEY_ZOOM),
            _ => return None,
        })
    }
}
