//! `cablescope simulate`: solve the static model for given tensions and print the result.

use super::globals::Globals;
use super::parse_list;
use super::report::SimulationReport;
use crate::model::{Profile, Robot, SolverOptions, solve_equilibrium};
use crate::session::console::print_out;

/// The robot of a `--profile` value: a profile file or a built-in name.
pub fn load_robot(spec: &str) -> Result<Robot, String> {
    let (profile, _) = Profile::resolve(spec).map_err(|e| e.to_string())?;
    Ok(Robot::from_profile(&profile))
}

/// `cablescope simulate`.
pub fn run(globals: &Globals, tensions: &str, json: bool) -> Result<(), String> {
    let robot = load_robot(globals.profile_or_default())?;
    let tensions = parse_list(tensions, "tension")?;
    let eq = solve_equilibrium(&robot, &tensions, None, &SolverOptions::default())
        .map_err(|e| e.to_string())?;
    let report = SimulationReport::new(&robot, &eq);
    if json {
        Ok(print_out(
            &(serde_json::to_string(&report).map_err(|e| e.to_string())? + "\n"),
        )?)
    } else {
        Ok(print_out(&report.to_text())?)
    }
}
