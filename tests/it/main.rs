//! The integration tests: one test binary, a module per area (they were one binary each).
//! The end-to-end tests of the real binary in tmux, on ptys, under kill -9 and on a full
//! disk are in `tests/e2e`.

#[path = "../support/mod.rs"]
mod support;

/// Every test thread may count its own allocations and heap (`speed_alloc`, `batch_memory`).
#[global_allocator]
static GLOBAL: support::alloc::Tracking = support::alloc::Tracking;

mod architecture;
mod batch_memory;
mod calibrate_channels;
mod calibrate_input;
mod calibrate_memory;
mod calibrate_model_error;
mod calibrate_paper;
mod calibrate_reading;
mod calibrate_recovery;
mod calibrate_undetermined;
mod cli_app;
mod cli_simulate;
mod docs_commands;
mod emit_feed;
mod estimate_bench;
mod estimate_bound;
mod estimate_channels;
mod estimate_cli;
mod estimate_coverage;
mod estimate_dense;
mod estimate_filter;
mod estimate_fit_test;
mod estimate_many;
mod estimate_noise;
mod estimate_noise_keys;
mod estimate_nonnegative;
mod estimate_reference;
mod estimate_slack;
mod estimate_sweep;
mod estimate_tracking;
mod estimate_uncertainty;
mod hostile_cli;
mod hostile_items;
mod integrity_cli;
mod integrity_files;
mod integrity_profiles;
mod integrity_records;
mod model_kinematics;
mod model_physics;
mod model_reference;
mod plot_figures;
mod plot_input;
mod plot_labels;
mod plot_panels;
mod profile_loading;
mod session_cells;
mod session_files;
mod session_row;
mod speed_alloc;
mod speed_search;
mod speed_tracking;
mod stream_channels;
mod stream_control;
mod stream_demo;
mod stream_filter;
mod stream_gauges;
mod stream_protocol;
mod stream_settings;
mod tui_alerts;
mod tui_components;
mod tui_control;
mod tui_fields;
mod tui_filter;
mod tui_gauges;
mod tui_history;
mod tui_inspect;
mod tui_key_tables;
mod tui_layout;
mod tui_live;
mod tui_profiles;
mod tui_replay;
mod tui_screen;
mod tui_send;
mod tui_sensors;
mod tui_side_view;
mod tui_snapshots;
mod tui_state;
mod tui_trust;
mod tui_views;
