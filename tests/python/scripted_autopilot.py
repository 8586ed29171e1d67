"""pymavlink (ardupilotmega dialect, MAVLink 2) as a scripted PX4 driving
`escapefield-mavlink fly`: heartbeat, position, attitude, local origin, an
empty obstacle ring, a GME east of the vehicle; it grants OFFBOARD when
asked, checks the setpoints' frame, type_mask, rate and values, then leaves
OFFBOARD as a pilot would and checks that the setpoints stop.

Usage: scripted_autopilot.py FLY_PORT
`fly` listens on udpin:127.0.0.1:FLY_PORT (run without --arm-and-takeoff:
the scripted vehicle is armed and hovering at 12 m).
Prints one JSON line with what it saw; exits non-zero on any failed check.
"""

import json
import math
import os
import sys
import time

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402

PORT = int(sys.argv[1])
ORIGIN = (47.397742, 8.545594, 488.0)
R = 6371000.0
POSCTL = 3 << 16
OFFBOARD = 6 << 16

m = mavutil.mavlink_connection(
    f"udpout:127.0.0.1:{PORT}", dialect="ardupilotmega", source_system=1, source_component=1
)
checks = []


def check(name, ok, detail=""):
    checks.append({"check": name, "ok": bool(ok), "detail": str(detail)})


def geodetic(east, north):
    """Local ENU metres to degE7 (flat earth: enough within 100 m)."""
    lat = ORIGIN[0] + math.degrees(north / R)
    lon = ORIGIN[1] + math.degrees(east / (R * math.cos(math.radians(ORIGIN[0]))))
    return int(round(lat * 1e7)), int(round(lon * 1e7))


mode = POSCTL
t0 = time.time()
setpoints = []  # (wall s, msg)
commands = []
takeover_wall = None
last = {"hb": -1.0, "state": -1.0, "gme": -1.0, "ring": -1.0}
while time.time() - t0 < 12.0:
    now = time.time() - t0
    boot_ms = int(now * 1000) + 1000
    if now - last["hb"] >= 0.5:
        m.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_QUADROTOR, mavutil.mavlink.MAV_AUTOPILOT_PX4,
                             1 | 128, mode, mavutil.mavlink.MAV_STATE_ACTIVE)
        m.mav.gps_global_origin_send(int(ORIGIN[0] * 1e7), int(ORIGIN[1] * 1e7), int(ORIGIN[2] * 1000), boot_ms * 1000)
        last["hb"] = now
    if now - last["state"] >= 0.02:
        # Hovering at 12 m over the origin, nose north (yaw 0 in NED).
        m.mav.attitude_send(boot_ms, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        m.mav.local_position_ned_send(boot_ms, 0.0, 0.0, -12.0, 0.0, 0.0, 0.0)
        last["state"] = now
    if now - last["ring"] >= 0.1:
        m.mav.obstacle_distance_send(boot_ms * 1000, 0, [4001] * 72, 5, 10, 4000, 5.0, 0.0, 12)
        last["ring"] = now
    if now - last["gme"] >= 0.3:
        lat, lon = geodetic(40.0, 0.0)  # the GME stands 40 m east
        # From the GME's tracker (system 2): fly takes the GME from its configured system only.
        m.mav.srcSystem = 2
        m.mav.follow_target_send(boot_ms, 1, lat, lon, ORIGIN[2], [0, 0, 0], [0, 0, 0], [0, 0, 0, 0],
                                 [0, 0, 0], [0, 0, 0], 0)
        m.mav.srcSystem = 1
        last["gme"] = now
    if takeover_wall is None and mode == OFFBOARD and len(setpoints) > 0 and now > 7.0:
        mode = POSCTL  # a pilot takes over
        m.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_QUADROTOR, mavutil.mavlink.MAV_AUTOPILOT_PX4,
                             1 | 128, mode, mavutil.mavlink.MAV_STATE_ACTIVE)
        takeover_wall = now
    msg = m.recv_match(blocking=True, timeout=0.005)
    while msg is not None:
        t = msg.get_type()
        if t == "SET_POSITION_TARGET_LOCAL_NED":
            setpoints.append((time.time() - t0, msg, mode))
        elif t == "COMMAND_LONG":
            commands.append((time.time() - t0, msg))
            if msg.command == mavutil.mavlink.MAV_CMD_DO_SET_MODE and int(msg.param2) == 6:
                mode = OFFBOARD
                m.mav.command_ack_send(msg.command, 0)
                m.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_QUADROTOR, mavutil.mavlink.MAV_AUTOPILOT_PX4,
                                     1 | 128, mode, mavutil.mavlink.MAV_STATE_ACTIVE)
            else:
                m.mav.command_ack_send(msg.command, 0)
        msg = m.recv_match(blocking=False)

check("setpoints received", len(setpoints) > 40, len(setpoints))
mode_req = [w for (w, c) in commands if c.command == mavutil.mavlink.MAV_CMD_DO_SET_MODE]
check("OFFBOARD asked for", len(mode_req) >= 1, len(mode_req))
if setpoints and mode_req:
    check("streamed >= 1 s before asking", mode_req[0] - setpoints[0][0] >= 0.95, mode_req[0] - setpoints[0][0])
check("never armed (no --arm-and-takeoff)", not any(c.command == 400 for _, c in commands))
check("frame LOCAL_NED", all(s.coordinate_frame == 1 for _, s, _ in setpoints))
check("type_mask 3527 or 2503", all(s.type_mask in (3527, 2503) for _, s, _ in setpoints),
      sorted({s.type_mask for _, s, _ in setpoints}))
check("addressed to system 1 component 1", all((s.target_system, s.target_component) == (1, 1) for _, s, _ in setpoints))
engaged = [(w, s) for w, s, md in setpoints if md == OFFBOARD and w > (mode_req[0] + 1.0 if mode_req else 0)]
if len(engaged) > 20:
    span = engaged[-1][0] - engaged[0][0]
    rate = (len(engaged) - 1) / span
    check("rate >= 19.5 Hz (wall clock, real-time autopilot: 20 Hz within the timing noise)", rate >= 19.5, round(rate, 2))
    # The GME is 40 m east at ground level, the drone at 12 m: fly east (NED vy > 0).
    vy = [s.vy for _, s in engaged[-20:]]
    vx = [abs(s.vx) for _, s in engaged[-20:]]
    check("heads east to the GME", min(vy) > 1.0 and max(vx) < 0.5 * min(vy), (min(vy), max(vx)))
    yaws = [s.yaw for _, s in engaged if s.type_mask == 2503]
    check("yaw toward the GME: east is 90 deg in NED", len(yaws) > 10 and all(abs(y - math.pi / 2) < 0.05 for y in yaws[-10:]),
          yaws[-3:])
    check("values finite", all(math.isfinite(v) for _, s in engaged for v in (s.vx, s.vy, s.vz, s.yaw)))
else:
    check("engaged setpoints", False, len(engaged))
if takeover_wall is not None:
    late = [w for w, _, _ in setpoints if w > takeover_wall + 0.1]
    check("setpoints stop after the takeover", len(late) == 0, len(late))
else:
    check("takeover happened", False)
print(json.dumps({"setpoints": len(setpoints), "commands": len(commands), "checks": checks}))
sys.exit(0 if all(c["ok"] for c in checks) else 1)
