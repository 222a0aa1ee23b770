//! The end-to-end tests: the real binary in tmux, on pseudo-terminals, killed with kill -9 and
//! on a full disk. They start children and ptys of their own; every wait is bounded.

#[path = "../support/mod.rs"]
mod support;

mod integrity_crash;
mod port_commands;
mod stream_gauges;
mod stream_pty;
mod tui_tmux;
mod tui_tmux_filter;
mod tui_tmux_gauges;
mod tui_tmux_inspect;
mod tui_tmux_replay;
mod tui_tmux_send;
mod tui_tmux_sensors;
