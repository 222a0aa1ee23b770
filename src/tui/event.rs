//! Everything the app reacts to, merged into one channel: terminal input, resizes and ticks.
//! A live stream's events arrive as [`Event::Source`].

use crate::stream::SourceEvent;
use crossterm::event::{self as term, KeyEvent, KeyEventKind};
use std::sync::mpsc::Sender;
use std::thread;
use std::time::Duration;

/// One event for the main loop.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Event {
    /// A key press (or repeat); releases are not sent.
    Key(KeyEvent),
    /// The terminal now has this many columns and rows.
    Resize(u16, u16),
    /// Time passed (redraws clocks, expires messages).
    Tick,
    /// A source failed and stopped; the text says why.
    SourceFailed(String),
    /// A command for a port could not be handed to it (no source runs, its reader ended).
    CommandRefused(String),
    /// What the live source reported (a sample, a bad line, a link change).
    Source(SourceEvent),
}

/// Reads terminal events on a thread until the receiver is gone.
pub fn spawn_terminal_reader(tx: Sender<Event>) -> thread::JoinHandle<()> {
    thread::spawn(move || {
        loop {
            let event = match term::read() {
                Ok(term::Event::Key(k)) if k.kind != KeyEventKind::Release => Event::Key(k),
                Ok(term::Event::Resize(w, h)) => Event::Resize(w, h),
                Ok(_) => continue,
                Err(e) => {
                    let _ = tx.send(Event::SourceFailed(format!("terminal input: {e}")));
                    return;
                }
            };
            if tx.send(event).is_err() {
                return;
            }
        }
    })
}

/// Sends a [`Event::Tick`] every `period` until the receiver is gone.
pub fn spawn_ticker(tx: Sender<Event>, period: Duration) -> thread::JoinHandle<()> {
    thread::spawn(move || {
        while tx.send(Event::Tick).is_ok() {
            thread::sleep(period);
        }
    })
}
