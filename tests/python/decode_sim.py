"""pymavlink (ardupilotmega dialect, MAVLink 2) as the companion of
`escapefield-mavlink sim`: it listens where the simulator sends, streams
velocity setpoints, asks for OFFBOARD and arms (so the scenario starts),
and decodes everything the simulator sends for a few seconds of its clock.

Usage: decode_sim.py PORT KIND SECONDS
  KIND is "3d" (expects OBSTACLE_DISTANCE_3D) or "2d" (expects
  OBSTACLE_DISTANCE and DISTANCE_SENSOR up and down).
Prints one JSON line with what it saw; exits non-zero on any failed check.
"""

import json
import math
import os
import sys
import time

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402

PORT, KIND, SECONDS = int(sys.argv[1]), sys.argv[2], float(sys.argv[3])
ORIGIN = (47.397742, 8.545594, 488.0)

m = mavutil.mavlink_connection(
    f"udpin:127.0.0.1:{PORT}", dialect="ardupilotmega", source_system=1, source_component=191
)
checks = []


def check(name, ok, detail=""):
    checks.append({"check": name, "ok": bool(ok), "detail": str(detail)})


counts = {}
bad = 0
first = {}
by_system = {}
orientations = set()
ring_hits = 0
last_boot_ms = 0
offboard_asked = armed_asked = False
sp_sent = 0
t_wall0 = time.time()
t_start_ms = None
while time.time() - t_wall0 < 60:
    msg = m.recv_match(blocking=True, timeout=0.2)
    if msg is None:
        continue
    t = msg.get_type()
    if t == "BAD_DATA":
        bad += 1
        continue
    counts[t] = counts.get(t, 0) + 1
    first.setdefault(t, msg)
    by_system.setdefault(t, set()).add(msg.get_srcSystem())
    if t == "OBSTACLE_DISTANCE" and any(d <= msg.max_distance for d in msg.distances):
        ring_hits += 1
    if t == "DISTANCE_SENSOR":
        orientations.add(msg.orientation)
    if t in ("LOCAL_POSITION_NED", "ATTITUDE"):
        last_boot_ms = max(last_boot_ms, msg.time_boot_ms)
    if t == "LOCAL_POSITION_NED":
        # Climb at 2 m/s: velocity only, as a companion would.
        m.mav.set_position_target_local_ned_send(
            last_boot_ms, 1, 1, mavutil.mavlink.MAV_FRAME_LOCAL_NED, 3527,
            0, 0, 0, 0, 0, -2.0, 0, 0, 0, 0, 0,
        )
        sp_sent += 1
        if sp_sent > 30 and not offboard_asked:
            m.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_DO_SET_MODE, 0, 1, 6, 0, 0, 0, 0, 0)
            offboard_asked = True
        if offboard_asked and not armed_asked and sp_sent > 40:
            m.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0)
            armed_asked = True
    if t == "HEARTBEAT" and msg.get_srcSystem() == 1 and msg.base_mode & 128 and t_start_ms is None:
        t_start_ms = last_boot_ms
    if t_start_ms is not None and last_boot_ms - t_start_ms > SECONDS * 1000:
        break

hb = first.get("HEARTBEAT")
check("no bad data", bad == 0, bad)
check("armed and started", t_start_ms is not None)
check("heartbeat PX4 quadrotor", hb is not None and hb.autopilot == 12 and hb.type == 2, hb)
lp = first.get("LOCAL_POSITION_NED")
check("local position", lp is not None and abs(lp.x) < 1e-3 and abs(lp.z) < 1e-3, lp)
att = first.get("ATTITUDE")
check("attitude finite", att is not None and all(math.isfinite(v) for v in (att.roll, att.pitch, att.yaw)), att)
o = first.get("GPS_GLOBAL_ORIGIN")
check(
    "GPS_GLOBAL_ORIGIN is the scenario's origin",
    o is not None and o.latitude == round(ORIGIN[0] * 1e7) and o.longitude == round(ORIGIN[1] * 1e7)
    and o.altitude == round(ORIGIN[2] * 1000),
    o,
)
h = first.get("HOME_POSITION")
check("HOME_POSITION", h is not None and abs(h.latitude - round(ORIGIN[0] * 1e7)) < 100, h)
ft = first.get("FOLLOW_TARGET")
check("FOLLOW_TARGET of the GME", ft is not None and ft.est_capabilities & 1 and ft.lat != 0, ft)
check("GME GLOBAL_POSITION_INT from system 2", 2 in by_system.get("GLOBAL_POSITION_INT", set()), by_system.get("GLOBAL_POSITION_INT"))
check("COMMAND_ACK", counts.get("COMMAND_ACK", 0) >= 2, counts.get("COMMAND_ACK"))
check("EXTENDED_SYS_STATE", counts.get("EXTENDED_SYS_STATE", 0) >= 1)
if KIND == "3d":
    p = first.get("OBSTACLE_DISTANCE_3D")
    check("OBSTACLE_DISTANCE_3D in body FRD", p is not None and p.frame == 12 and p.max_distance > 0, p)
    check("many 3-D points", counts.get("OBSTACLE_DISTANCE_3D", 0) > 100, counts.get("OBSTACLE_DISTANCE_3D"))
else:
    od = first.get("OBSTACLE_DISTANCE")
    check(
        "OBSTACLE_DISTANCE 72 sectors of 5 deg, body FRD",
        od is not None and len(od.distances) == 72 and od.increment == 5 and od.frame == 12,
        od,
    )
    check("the ring sees the box", ring_hits > 0, ring_hits)
    check(
        "DISTANCE_SENSOR up (PITCH_90) and down (PITCH_270) with every ring",
        orientations == {24, 25} and counts.get("DISTANCE_SENSOR", 0) >= 2 * counts.get("OBSTACLE_DISTANCE", 0) > 0,
        (orientations, counts.get("DISTANCE_SENSOR")),
    )
lp_rate = counts.get("LOCAL_POSITION_NED", 0)
check("state stream", lp_rate > 100, lp_rate)
print(json.dumps({"counts": counts, "bad_data": bad, "checks": checks}))
sys.exit(0 if all(c["ok"] for c in checks) else 1)
