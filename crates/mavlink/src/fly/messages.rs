//! `fly`'s handling of the messages it receives: the autopilot's state,
//! origin, sensors and mode; the GME's reports; everything else counted.

use super::*;

/// A jump back of the autopilot's clock by more than this is a reboot, s
/// (reordered state messages come back by less).
const REBOOT_JUMP_S: f64 = 1.0;
/// ... and by more than this after no vehicle state for
/// [`REBOOT_SILENCE_S`], s.
const REBOOT_JUMP_AFTER_SILENCE_S: f64 = 0.1;
/// A restarting autopilot is silent at least this long, s of wall clock
/// (longer than a late or reordered state message can be).
const REBOOT_SILENCE_S: f64 = 0.8;

impl Fly<'_> {
    pub(super) fn handle(&mut self, f: Frame) {
        let m = &self.cfg.mavlink;
        if f.system_id == m.system_id && f.component_id == m.component_id {
            return; // our own messages echoed by a router
        }
        let lost = self
            .sequences
            .observe(f.system_id, f.component_id, f.sequence);
        if lost > 0 && self.ap.is_some_and(|ap| ap.system_id == f.system_id) {
            // Range points come from the autopilot's system: some may be lost.
            self.clouds.on_loss();
        }
        if self.ap.is_none() {
            if let MavMessage::HEARTBEAT(hb) = &f.msg {
                self.maybe_autopilot(&f, hb);
            }
            if self.ap.is_none() {
                self.counters.before_autopilot += 1;
                return;
            }
        }
        let Some(ap) = self.ap else { return };
        let gme_ok_ft = m.gme_source != GmeSource::GlobalPositionInt;
        let gme_ok_gpi = m.gme_source != GmeSource::FollowTarget;
        if let MavMessage::FOLLOW_TARGET(ft) = &f.msg {
            if !gme_ok_ft {
                self.counters.unused += 1;
            } else if f.system_id != m.gme_system_id {
                // Only the configured GME source: anyone else's target is not ours.
                self.counters.gme_rejected_source += 1;
            } else {
                match &self.origin {
                    Some(o) => match gme_from_follow_target(ft, o) {
                        Some(fix) => self.gme_fix(fix),
                        None => self.counters.gme_rejected_implausible += 1,
                    },
                    None => self.counters.gme_without_origin += 1,
                }
            }
            return;
        }
        if f.system_id == m.gme_system_id && f.system_id != ap.system_id {
            match &f.msg {
                MavMessage::GLOBAL_POSITION_INT(g) if gme_ok_gpi => match &self.origin {
                    Some(o) => match gme_from_global_position(g, o) {
                        Some(fix) => self.gme_fix(fix),
                        None => self.counters.gme_rejected_implausible += 1,
                    },
                    None => self.counters.gme_without_origin += 1,
                },
                _ => self.counters.unused += 1,
            }
            return;
        }
        if f.system_id != ap.system_id {
            self.counters.foreign += 1;
            return;
        }
        let from_autopilot = f.component_id == ap.component_id;
        match &f.msg {
            MavMessage::HEARTBEAT(hb) if from_autopilot => self.heartbeat(hb),
            MavMessage::LOCAL_POSITION_NED(lp) if from_autopilot => {
                let t = f64::from(lp.time_boot_ms) * 1e-3;
                self.clock(t);
                let yaw = self.attitude.map_or(0.0, |(_, q)| yaw_of(q));
                if let Some(mut s) = vehicle_state(lp, yaw) {
                    // Altitudes are above home (the ground), not above the
                    // local origin (PX4's home sits above local z = 0).
                    s.pos_m.z -= self.home_local_z_m();
                    self.counters.states += 1;
                    self.state = Some(s);
                    self.state_wall = Some(Instant::now());
                    if self.state_lost {
                        self.state_lost = false;
                        self.activate = true;
                        self.event("vehicle state back: resuming".into());
                    }
                    let q = self
                        .attitude
                        .map_or(DQuat::from_rotation_z(yaw), |(_, q)| q);
                    self.poses.push(Pose {
                        t_s: s.t_s,
                        pos_m: s.pos_m,
                        world_from_body: q,
                    });
                    self.clouds.on_state(s.t_s);
                    self.maybe_tick(s.t_s);
                }
            }
            MavMessage::ATTITUDE(a) if from_autopilot => {
                let t = f64::from(a.time_boot_ms) * 1e-3;
                let (r, p, y) = (f64::from(a.roll), f64::from(a.pitch), f64::from(a.yaw));
                if r.is_finite() && p.is_finite() && y.is_finite() {
                    self.clock(t);
                    self.attitude = Some((t, world_from_body(r, p, y)));
                }
            }
            MavMessage::GPS_GLOBAL_ORIGIN(o) => {
                let g = LatLonAlt::from_int(o.latitude, o.longitude, o.altitude);
                if g.is_valid() {
                    let new = LocalOrigin::new(g);
                    if self
                        .origin
                        .is_none_or(|old| !self.origin_from_gps || old.origin() != g)
                    {
                        let had = self.origin.is_some() && self.origin_from_gps;
                        self.origin = Some(new);
                        self.origin_from_gps = true;
                        self.event(format!(
                            "local origin {}: {:.7}, {:.7}, {:.2} m (GPS_GLOBAL_ORIGIN)",
                            if had { "moved" } else { "known" },
                            g.lat_deg,
                            g.lon_deg,
                            g.alt_m
                        ));
                    }
                } else {
                    self.counters.sensor_rejected += 1;
                }
            }
            MavMessage::PARAM_VALUE(p) if from_autopilot => self.param_value(p),
            MavMessage::TIMESYNC(ts) if from_autopilot => {
                let now_ns = self.timesync_now_ns();
                let ours = ts.target_system == 0 || ts.target_system == m.system_id;
                if ts.tc1 == 0 && ours {
                    // The autopilot syncs with us (PX4 does): answer it.
                    self.send(&MavMessage::TIMESYNC(TIMESYNC_DATA {
                        tc1: now_ns,
                        ts1: ts.ts1,
                        target_system: f.system_id,
                        target_component: f.component_id,
                    }));
                } else if ours {
                    self.round_trip.answer(ts.tc1, ts.ts1, now_ns);
                }
            }
            MavMessage::HOME_POSITION(h) => {
                let home_m = ned_to_enu([f64::from(h.x), f64::from(h.y), f64::from(h.z)]);
                let g = LatLonAlt::from_int(h.latitude, h.longitude, h.altitude);
                if home_m.is_finite() && g.is_valid() {
                    self.home_m = Some(home_m);
                    if self.origin.is_none() {
                        // The origin is where home's local position points back to.
                        let at_home = LocalOrigin::new(g);
                        let o = at_home.to_geodetic(-home_m);
                        self.origin = Some(LocalOrigin::new(o));
                        self.event(format!(
                            "local origin known: {:.7}, {:.7}, {:.2} m (from HOME_POSITION)",
                            o.lat_deg, o.lon_deg, o.alt_m
                        ));
                    }
                } else {
                    self.counters.sensor_rejected += 1;
                }
            }
            MavMessage::EXTENDED_SYS_STATE(e) if from_autopilot => {
                if let Some(ap) = self.ap.as_mut() {
                    ap.in_air = match e.landed_state {
                        MavLandedState::MAV_LANDED_STATE_UNDEFINED => None,
                        MavLandedState::MAV_LANDED_STATE_ON_GROUND => Some(false),
                        _ => Some(true),
                    };
                }
            }
            MavMessage::OBSTACLE_DISTANCE(od) => {
                let t = self.range_time(boot_time_of_usec(od.time_usec));
                match decode_obstacle_distance(od, t) {
                    Ok(ring) => self.pending_ring = Some(ring),
                    Err(_) => self.counters.sensor_rejected += 1,
                }
            }
            MavMessage::DISTANCE_SENSOR(ds) => match decode_distance_sensor(ds) {
                Ok(mut r) => {
                    r.t_s = self.range_time(Some(r.t_s));
                    if let Some(pose) = self.poses.latest() {
                        // The pose's altitude is above home: the ground is at 0.
                        self.pilot.push_vertical(vertical_reading(&r, &pose, 0.0));
                    }
                }
                Err(_) => self.counters.sensor_rejected += 1,
            },
            MavMessage::OBSTACLE_DISTANCE_3D(p) => {
                // The set is grouped by the sender's stamp; its pose is that
                // of the stamp mapped to the autopilot's clock.
                let t = self.range_time_of(Some(f64::from(p.time_boot_ms) * 1e-3));
                // A local-frame point is above the local origin; the pose is
                // above home: the pose in the local frame puts it right.
                let home_z_m = self.home_local_z_m();
                let pose = self.poses.at(t).map(|q| Pose {
                    pos_m: q.pos_m + DVec3::Z * home_z_m,
                    ..q
                });
                if self.clouds.push(p, pose.as_ref()).is_err() {
                    self.counters.sensor_rejected += 1;
                }
                self.counters.points_out_of_range = self.clouds.out_of_range;
            }
            MavMessage::COMMAND_ACK(a) if from_autopilot => {
                let ours = a.target_system == 0 || a.target_system == self.cfg.mavlink.system_id;
                let watched = matches!(
                    a.command,
                    MavCmd::MAV_CMD_DO_SET_MODE
                        | MavCmd::MAV_CMD_COMPONENT_ARM_DISARM
                        | MavCmd::MAV_CMD_NAV_TAKEOFF
                );
                if ours && watched && a.result != MavResult::MAV_RESULT_ACCEPTED {
                    self.event(format!(
                        "autopilot answered {:?} to {:?}",
                        a.result, a.command
                    ));
                }
            }
            MavMessage::STATUSTEXT(s) => {
                let text = s
                    .text
                    .to_str()
                    .unwrap_or("")
                    .trim_end_matches('\0')
                    .to_string();
                if !text.is_empty() {
                    self.event(format!("autopilot says: {text}"));
                }
            }
            _ => self.counters.unused += 1,
        }
    }

    pub(super) fn maybe_autopilot(&mut self, f: &Frame, hb: &HEARTBEAT_DATA) {
        let m = &self.cfg.mavlink;
        let fw = match hb.autopilot {
            MavAutopilot::MAV_AUTOPILOT_PX4 => Some(Firmware::Px4),
            MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA => Some(Firmware::ArduPilot),
            _ => None,
        };
        let wanted = if m.autopilot_system_id != 0 {
            f.system_id == m.autopilot_system_id && f.component_id == m.autopilot_component_id
        } else {
            f.component_id == m.autopilot_component_id && fw.is_some()
        };
        if !wanted {
            return;
        }
        let firmware = fw.unwrap_or(Firmware::Px4);
        self.ap = Some(Autopilot {
            system_id: f.system_id,
            component_id: f.component_id,
            firmware,
            armed: hb
                .base_mode
                .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED),
            custom_mode: hb.custom_mode,
            last_heartbeat: Instant::now(),
            in_air: None,
        });
        self.event(format!(
            "autopilot found: system {} component {}, {:?}{}, mode {}, {}",
            f.system_id,
            f.component_id,
            firmware,
            if fw.is_none() {
                " (assumed: it says neither PX4 nor ArduPilot)"
            } else {
                ""
            },
            mode_name(firmware, hb.custom_mode),
            if hb
                .base_mode
                .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED)
            {
                "armed"
            } else {
                "disarmed"
            }
        ));
    }

    pub(super) fn heartbeat(&mut self, hb: &HEARTBEAT_DATA) {
        if let Some(ap) = self.ap.as_mut() {
            ap.armed = hb
                .base_mode
                .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED);
            ap.custom_mode = hb.custom_mode;
            ap.last_heartbeat = Instant::now();
        }
        self.engage_step();
    }

    /// Advances the autopilot clock; a jump back of more than
    /// [`REBOOT_JUMP_S`], or of more than [`REBOOT_JUMP_AFTER_SILENCE_S`]
    /// after no vehicle state for [`REBOOT_SILENCE_S`] (an autopilot that
    /// restarted soon after its boot), is a reboot.
    pub(super) fn clock(&mut self, t_s: f64) {
        let silent = self
            .state_wall
            .is_some_and(|w| w.elapsed().as_secs_f64() >= REBOOT_SILENCE_S);
        let back_by = |now: f64| now - t_s;
        match self.now_s {
            Some(now)
                if back_by(now) > REBOOT_JUMP_S
                    || (silent && back_by(now) > REBOOT_JUMP_AFTER_SILENCE_S) =>
            {
                self.event(format!(
                    "autopilot clock went back from {now:.3} s to {t_s:.3} s (reboot?): state, obstacles and GME reset"
                ));
                self.now_s = Some(t_s);
                self.poses = PoseHistory::default();
                self.next_tick_s = None;
                self.pilot.reset();
                self.fill.reset();
                self.round_trip.reset();
                self.sequences.reset();
                self.last_gme_fix = None;
                self.activate = true;
            }
            Some(now) if t_s <= now => {}
            _ => self.now_s = Some(t_s),
        }
    }

    /// The time of a range reading stamped `stamp_s` (its sender's clock),
    /// as `mavlink.range_timestamps` says: the arrival time by default; the
    /// stamp when told it is on the autopilot's clock; `auto`: the stamp when
    /// within 5 s of the autopilot's clock, else the arrival.
    pub(super) fn range_time(&mut self, stamp_s: Option<f64>) -> f64 {
        let t = self.range_time_of(stamp_s);
        if t == self.t() && stamp_s != Some(t) {
            self.counters.range_arrival_stamped += 1;
        }
        t
    }

    /// [`Fly::range_time`] without counting (for each point of a 3-D set).
    pub(super) fn range_time_of(&self, stamp_s: Option<f64>) -> f64 {
        let now = self.t();
        match (self.cfg.mavlink.range_timestamps, stamp_s) {
            (SourceTimestamps::Arrival, _) | (_, None) => now,
            (SourceTimestamps::Message, Some(t)) => t,
            (SourceTimestamps::Auto, Some(t)) if (t - now).abs() <= 5.0 => t,
            (SourceTimestamps::Auto, Some(_)) => now,
        }
    }

    /// Takes a GME fix that passes the plausibility gates: finite, within
    /// [`GME_MAX_RANGE_M`] of the local origin horizontally and
    /// [`GME_MAX_HEIGHT_M`] vertically, and no faster than
    /// [`GME_MAX_SPEED_MPS`] (plus [`GME_JUMP_SLACK_M`] of noise) from the
    /// last one taken. After `failsafe.gme_stale_s` without a fix taken, the
    /// next one in range is taken whatever the jump (the GME may have been
    /// moved): a flood of implausible reports ends in the GME-stale hold,
    /// never in chasing them.
    pub(super) fn gme_fix(&mut self, fix: GmeFix) {
        let now = self.t();
        let p = fix.pos_m;
        let in_range = p.is_finite()
            && p.truncate().length() <= GME_MAX_RANGE_M
            && p.z.abs() <= GME_MAX_HEIGHT_M;
        if !in_range {
            self.counters.gme_rejected_implausible += 1;
            return;
        }
        if let Some((t_last, p_last)) = self.last_gme_fix {
            let dt = (now - t_last).max(0.0);
            let fresh = dt <= self.failsafe().gme_stale_s;
            let jump = (p - p_last).truncate().length();
            if fresh && jump > GME_MAX_SPEED_MPS * dt + GME_JUMP_SLACK_M {
                self.counters.gme_rejected_implausible += 1;
                return;
            }
        }
        self.last_gme_fix = Some((now, p));
        let plausible = fix.t_msg_s <= now + 0.5 && fix.t_msg_s >= now - 10.0;
        let t_s = match self.cfg.mavlink.gme_timestamps {
            SourceTimestamps::Message => fix.t_msg_s,
            SourceTimestamps::Arrival => now,
            SourceTimestamps::Auto if plausible => fix.t_msg_s,
            SourceTimestamps::Auto => now,
        };
        if t_s == now && fix.t_msg_s != now {
            self.counters.gme_arrival_stamped += 1;
        }
        self.counters.gme_reports += 1;
        if let Some(w) = self.log.as_ref() {
            w.gme_report(now, fix.t_msg_s, fix.pos_m);
        }
        self.pilot.push_gme(GmeReport {
            t_s,
            pos_m: fix.pos_m,
        });
    }
}
