//! `fly`'s wall-clock checks (link loss, no vehicle state: the pilot's
//! thresholds) with the periodic sends (HEARTBEAT, origin requests, message
//! rates). The failsafes on the autopilot clock (GME or range data stale)
//! are the pilot's own.

use super::*;

impl Fly<'_> {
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
        if self
            .last_timesync_sent
            .is_none_or(|t| now.duration_since(t) >= Duration::from_secs(1))
        {
            self.last_timesync_sent = Some(now);
            let (tc1, ts1) = self.round_trip.request(self.timesync_now_ns());
            self.send(&MavMessage::TIMESYNC(TIMESYNC_DATA {
                tc1,
                ts1,
                target_system: ap.system_id,
                target_component: ap.component_id,
            }));
        }
        if ap.last_heartbeat.elapsed().as_secs_f64() > self.failsafe().link_lost_s {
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
            .is_none_or(|t| t.elapsed().as_secs_f64() > self.failsafe().state_stale_s);
        if streaming && stale {
            if !self.state_lost {
                self.state_lost = true;
                self.event(format!(
                    "failsafe: no vehicle state (LOCAL_POSITION_NED) for {:.2} s: sending zero velocity",
                    self.failsafe().state_stale_s
                ));
            }
            if self
                .last_brake_sent
                .is_none_or(|t| t.elapsed().as_secs_f64() >= self.period_s)
            {
                self.last_brake_sent = Some(Instant::now());
                let out = self.pilot.step_without_state(self.t());
                self.send_setpoint(&out.setpoint);
            }
        }
    }
}
