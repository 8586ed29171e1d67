//! The simulation loop with the on-board stack in it.
//!
//! Physics steps every [`PHYSICS_DT_S`]; the lidar scans at its own rate, the
//! GME reports arrive as the channel delivers them, and the planner runs at
//! `drone.control_rate_hz` on the latest scan and the latest GME estimate.
//! Every planner step is logged. The run stops at the first collision.

use std::time::Instant;

use escapefield_onboard::gme::GmeReport;
use escapefield_onboard::pilot::{FailsafeConfig, Pilot};
use escapefield_onboard::planner::{Planner, PlannerChoice, PlannerKind};
use escapefield_onboard::types::{Setpoint, VehicleState};
use escapefield_scenario::{Scenario, SensorKind};
use escapefield_vehicle::VelocityCommand;

use crate::log::{LogRow, Recording, ReportRecord, RunLog, ScanRecord};
use crate::world_sim::{steps_per, Simulation, PHYSICS_DT_S};

/// Why a run could not start.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The scenario's `[planner.NAME]` table does not fit the planner's constants.
    #[error("scenario `{scenario}`: table `planner.{planner}`: {message}")]
    PlannerParams {
        /// The scenario's name.
        scenario: String,
        /// The planner's name.
        planner: String,
        /// What is wrong.
        message: String,
    },
}

/// The planner `kind` for `scenario`, with the constants of its
/// `[planner.NAME]` table if it has one.
pub fn make_planner(scenario: &Scenario, kind: PlannerKind) -> Result<Box<dyn Planner>, SimError> {
    scenario
        .onboard()
        .planner_for(kind)
        .map_err(|message| SimError::PlannerParams {
            scenario: scenario.name.clone(),
            planner: kind.name().to_string(),
            message,
        })
}

/// The pilot that flies `scenario` with the planner `choice` (a
/// [`PlannerKind`] is the plain name): the scenario's on-board tables, the
/// default failsafes; a bare choice without the braking guarantee.
pub fn make_pilot(
    scenario: &Scenario,
    choice: impl Into<PlannerChoice>,
) -> Result<Pilot, SimError> {
    let choice = choice.into();
    let planner = make_planner(scenario, choice.kind)?;
    let cfg = scenario.onboard().pilot_config(FailsafeConfig::default());
    Ok(Pilot::new(cfg.flown_as(choice), planner))
}

/// Runs `scenario` with the planner `choice` (a [`PlannerKind`] is the plain
/// name) and returns the log.
///
/// Deterministic: the same scenario (and seed) gives the same log, apart from
/// the wall-clock `planner_step_us` column.
pub fn run(scenario: &Scenario, choice: impl Into<PlannerChoice>) -> Result<RunLog, SimError> {
    run_with(scenario, choice.into(), false)
}

/// [`run`], with the log's [`Recording`] (every scan's hit points, every GME
/// report, the attitude and the GME estimate at each row) for the MCAP flight
/// log. The flight is the same as [`run`]'s: recording only copies.
pub fn run_recorded(
    scenario: &Scenario,
    choice: impl Into<PlannerChoice>,
) -> Result<RunLog, SimError> {
    run_with(scenario, choice.into(), true)
}

fn run_with(scenario: &Scenario, choice: PlannerChoice, record: bool) -> Result<RunLog, SimError> {
    let mut pilot = make_pilot(scenario, choice)?;
    let mut sim = Simulation::new(scenario);

    let plan_every = steps_per(scenario.drone.control_rate_hz);
    let is_oracle = scenario.sensor.kind == SensorKind::Oracle;
    let total_steps = (scenario.duration_s / PHYSICS_DT_S).round() as u64;

    let vehicle_state = |sim: &Simulation| {
        let truth = sim.truth();
        VehicleState {
            t_s: sim.t_s(),
            pos_m: truth.pos_m,
            vel_mps: truth.vel_mps,
            yaw_rad: sim.yaw_rad(),
        }
    };
    let mut setpoint = Setpoint::HOLD;
    pilot.activate(0.0, &setpoint, &vehicle_state(&sim));

    let mut rows = Vec::with_capacity((total_steps / plan_every + 2) as usize);
    let mut recording = record.then(Recording::default);
    // The attitude and the pilot's GME estimate at a row, for the recording.
    let record_row = |recording: &mut Option<Recording>, sim: &Simulation, pilot: &Pilot| {
        if let Some(r) = recording.as_mut() {
            r.attitudes.push(sim.truth().world_from_body);
            let g = pilot.gme_estimate(sim.t_s());
            r.gme_estimates.push((g.pos_m, g.heading_rad));
        }
    };
    let mut pending_scan = None;
    let mut last_out = None;
    let row_of = |sim: &mut Simulation,
                  out: &escapefield_onboard::planner::PlanOutput,
                  shield: escapefield_onboard::pilot::ShieldAction,
                  (planner_step_us, planner_cpu_us): (f64, f64)| {
        LogRow {
            forces: out.forces,
            escape_case: out.escape_case,
            escape_side: out.escape_side,
            status: out.status,
            shield,
            planner_step_us,
            planner_cpu_us,
            ..sim.log_row(out.setpoint.vel_mps)
        }
    };

    loop {
        let step = sim.steps();
        if sim.scan_due() {
            pending_scan = sim.scan();
            if let (Some(r), Some(scan)) = (recording.as_mut(), pending_scan.as_ref()) {
                let truth = sim.truth();
                r.scans.push(ScanRecord {
                    t_s: scan.t_s,
                    hits_body_m: escapefield_flightlog::hits_in_body(
                        scan,
                        truth.pos_m,
                        truth.world_from_body,
                    ),
                });
            }
        }
        if step.is_multiple_of(plan_every) {
            let t_s = sim.t_s();
            for r in sim.poll_reports() {
                if let Some(rec) = recording.as_mut() {
                    rec.reports.push(ReportRecord {
                        t_arrival_s: t_s,
                        t_fix_s: r.t_fix_s,
                        pos_m: r.pos_m,
                    });
                }
                pilot.push_gme(GmeReport {
                    t_s: r.t_fix_s,
                    pos_m: r.pos_m,
                });
            }
            let state = vehicle_state(&sim);
            // The oracle's exact geometry is the sensor's work, not perception's: fetched before the clock starts.
            let exact = (is_oracle && !sim.sensor_out()).then(|| sim.oracle());
            let started = Instant::now();
            let started_cpu = cpu_time::ThreadTime::try_now().ok();
            if let Some(scan) = pending_scan.take() {
                pilot.push_scan(&scan, &state);
            } else if let Some(exact) = exact.as_deref() {
                pilot.push_exact(t_s, exact);
            }
            let pilot_out = pilot.step(t_s, &state);
            let shield = pilot_out.shield;
            let Some(out) = pilot_out.plan else {
                // The pilot always plans while it has a state and is not stopped.
                break;
            };
            let planner_step_us = started.elapsed().as_secs_f64() * 1e6;
            let planner_cpu_us = started_cpu
                .and_then(|c| c.try_elapsed().ok())
                .map_or(f64::NAN, |d| d.as_secs_f64() * 1e6);
            setpoint = out.setpoint;
            rows.push(row_of(
                &mut sim,
                &out,
                shield,
                (planner_step_us, planner_cpu_us),
            ));
            record_row(&mut recording, &sim, &pilot);
            last_out = Some((out, shield));
        }
        if step >= total_steps {
            break;
        }
        let command = VelocityCommand {
            vel_mps: setpoint.vel_mps,
            yaw_rad: setpoint.yaw_rad,
        };
        if sim.step(&command).is_some() || sim.divergence().is_some() {
            // Log the state at the collision, with the setpoint in force (not a non-finite one).
            if let Some((out, shield)) = last_out.as_ref().filter(|_| sim.divergence().is_none()) {
                rows.push(row_of(&mut sim, out, *shield, (0.0, 0.0)));
                record_row(&mut recording, &sim, &pilot);
            }
            break;
        }
    }

    Ok(RunLog {
        scenario: scenario.clone(),
        planner: choice.name(),
        rows,
        collision: sim.collision(),
        divergence: sim.divergence(),
        end_s: sim.t_s(),
        recording,
    })
}
