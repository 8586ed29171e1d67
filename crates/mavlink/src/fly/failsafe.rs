//! `fly`'s failsafes: the setpoint while GME reports or obstacle data are
//! stale, and the wall-clock checks (link loss, no vehicle state) with the
//! periodic sends (HEARTBEAT, origin requests, message rates).

use super::*;

impl Fly<'_> {
    pub(super) fn engaged_setpoint(
        &mut self,
        t_s: f64,
        state: &VehicleState,
        estimate: &GmeEstimate,
        obstacles: &[TrackedObstacle],
    ) -> (Setpoint, Option<PlanOutput>, &'static str) {
        let fs_cfg = &self.cfg.failsafe;
        let gain = fs_cfg.hold_gain_per_s;
        let obstacle_age = self.last_obstacle_s.map_or(f64::INFINITY, |t| t_s - t);
        let obstacle_stale = obstacle_age > fs_cfg.obstacle_stale_s;
        let gme_stale = estimate.stale || !estimate.valid;
        if obstacle_stale {
            if self.fs.obstacle_hold_z_m.is_none() {
                self.fs.obstacle_hold_z_m = Some(state.pos_m.z);
                let age = if obstacle_age.is_finite() {
                    format!("{obstacle_age:.2} s old")
                } else {
                    "none yet".into()
                };
                self.event(format!(
                    "failsafe: obstacle data stale ({age}, limit {:.2} s): braking to zero horizontal velocity",
                    fs_cfg.obstacle_stale_s
                ));
            }
            let z = self.fs.obstacle_hold_z_m.unwrap_or(state.pos_m.z);
            let v = DVec3::new(0.0, 0.0, (z - state.pos_m.z) * gain);
            let sp = Setpoint {
                vel_mps: self.limits.clamp_velocity(v),
                yaw_rad: None,
            };
            return (sp, None, "obstacle-stale");
        }
        if self.fs.obstacle_hold_z_m.take().is_some() {
            self.activate = true;
            self.event("obstacle data back: resuming".into());
        }
        if gme_stale {
            if self.fs.gme_hold_m.is_none() {
                let p = state.pos_m;
                let hold = DVec3::new(p.x, p.y, p.z.max(self.limits.min_altitude_m));
                self.fs.gme_hold_m = Some(hold);
                let age = if estimate.valid {
                    format!("newest {:.2} s old", estimate.age_s)
                } else {
                    "none yet".into()
                };
                self.event(format!(
                    "failsafe: GME reports stale ({age}, limit {:.2} s): holding position at ({:.1}, {:.1}, {:.1}) m",
                    fs_cfg.gme_stale_s, hold.x, hold.y, hold.z
                ));
            }
            let hold = self.fs.gme_hold_m.unwrap_or(state.pos_m);
            let mut v = (hold - state.pos_m) * gain;
            let h = v.truncate().length();
            if h > fs_cfg.hold_max_speed_mps {
                let k = fs_cfg.hold_max_speed_mps / h;
                v.x *= k;
                v.y *= k;
            }
            let sp = Setpoint {
                vel_mps: self.limits.clamp_velocity(v),
                yaw_rad: None,
            };
            return (sp, None, "gme-stale");
        }
        if self.fs.gme_hold_m.take().is_some() {
            self.activate = true;
            self.event("GME reports back: following".into());
        }
        if self.activate {
            self.activate = false;
            let last = self.last_sp;
            self.planner.activate(t_s, &last, state);
        }
        let out = self.planner.plan(&PlanInput {
            t_s,
            vehicle: state,
            gme: estimate,
            obstacles,
        });
        (out.setpoint, Some(out), "engaged")
    }

    pub(super) fn housekeeping(&mut self) {
        let now = Instant::now();
        if self
            .last_heartbeat_sent
            .is_none_or(|t| now.duration_since(t) >= Duration::from_secs(1))
        {
            self.last_heartbeat_sent = Some(now);
            self.send(&MavMessage::HEARTBEAT(HEARTBEAT_DATA {
                custom_mode: 0,
                mavtype: MavType::MAV_TYPE_ONBOARD_CONTROLLER,
                autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
                base_mode: MavModeFlag::empty(),
                system_status: MavState::MAV_STATE_ACTIVE,
                mavlink_version: 3,
            }));
        }
        let Some(ap) = self.ap else {
            if self.wait_s > 0.0 && self.started.elapsed().as_secs_f64() > self.wait_s {
                self.stop(StopReason::NoAutopilot);
            }
            return;
        };
        if ap.last_heartbeat.elapsed().as_secs_f64() > self.cfg.failsafe.link_lost_s {
            self.stop(StopReason::LinkLost);
            return;
        }
        if self.origin.is_none()
            && self
                .last_origin_request
                .is_none_or(|t| now.duration_since(t) >= Duration::from_secs(2))
        {
            self.last_origin_request = Some(now);
            self.command(
                MavCmd::MAV_CMD_REQUEST_MESSAGE,
                [49.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            );
            self.command(
                MavCmd::MAV_CMD_REQUEST_MESSAGE,
                [242.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            );
        }
        if !self.rates_requested && self.cfg.mavlink.request_rates {
            self.rates_requested = true;
            for id in [32.0f32, 30.0] {
                self.command(
                    MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
                    [id, 20_000.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                );
            }
        }
        // No vehicle state while setpoints are due: brake, on the wall clock.
        let streaming = matches!(
            self.phase,
            Phase::Streaming { .. }
                | Phase::RequestMode { .. }
                | Phase::Arming { .. }
                | Phase::Engaged
        );
        let stale = self
            .state_wall
            .is_none_or(|t| t.elapsed().as_secs_f64() > self.cfg.failsafe.state_stale_s);
        if streaming && stale {
            if !self.fs.state_lost {
                self.fs.state_lost = true;
                self.event(format!(
                    "failsafe: no vehicle state (LOCAL_POSITION_NED) for {:.2} s: sending zero velocity",
                    self.cfg.failsafe.state_stale_s
                ));
            }
            if self
                .last_brake_sent
                .is_none_or(|t| t.elapsed().as_secs_f64() >= self.period_s)
            {
                self.last_brake_sent = Some(Instant::now());
                self.send_setpoint(&Setpoint::HOLD);
            }
        }
    }
}
