"""MAVSDK (the `mavsdk` package's bundled mavsdk_server) connects to
`escapefield-mavlink sim` as to an autopilot, reads its position, arms it,
flies it up in offboard velocity mode and sees the position change.

Usage: mavsdk_sim.py SIM_PORT GRPC_PORT
The simulator sends to udpout:127.0.0.1:SIM_PORT, where mavsdk_server listens.
Prints one JSON line with what it saw; exits non-zero on any failed check.
"""

import asyncio
import json
import sys

from mavsdk import System
from mavsdk.offboard import VelocityNedYaw

SIM_PORT, GRPC_PORT = int(sys.argv[1]), int(sys.argv[2])
ORIGIN = (47.397742, 8.545594, 488.0)
checks = []


def check(name, ok, detail=""):
    checks.append({"check": name, "ok": bool(ok), "detail": str(detail)})


async def first(gen, timeout):
    async def take():
        async for x in gen:
            return x
    return await asyncio.wait_for(take(), timeout)


async def main():
    drone = System(port=GRPC_PORT)
    await drone.connect(system_address=f"udpin://127.0.0.1:{SIM_PORT}")
    async def connected():
        async for s in drone.core.connection_state():
            if s.is_connected:
                return True
    check("connected", await asyncio.wait_for(connected(), 30))
    pos = await first(drone.telemetry.position(), 20)
    check("latitude at the scenario origin", abs(pos.latitude_deg - ORIGIN[0]) < 1e-5, pos.latitude_deg)
    check("longitude at the scenario origin", abs(pos.longitude_deg - ORIGIN[1]) < 1e-5, pos.longitude_deg)
    check("absolute altitude 488 m", abs(pos.absolute_altitude_m - ORIGIN[2]) < 0.1, pos.absolute_altitude_m)
    check("on the ground", abs(pos.relative_altitude_m) < 0.1, pos.relative_altitude_m)
    pv = await first(drone.telemetry.position_velocity_ned(), 20)
    check("local NED position at the start", abs(pv.position.north_m) < 0.01 and abs(pv.position.down_m) < 0.01, pv.position)
    fm = await first(drone.telemetry.flight_mode(), 20)
    check("flight mode known (PX4 custom mode)", str(fm) in ("POSCTL", "HOLD"), fm)
    await drone.action.arm()
    armed = await first(drone.telemetry.armed(), 10)
    async def until_armed():
        async for a in drone.telemetry.armed():
            if a:
                return True
    check("armed through MAVSDK", armed or await asyncio.wait_for(until_armed(), 10))
    await drone.offboard.set_velocity_ned(VelocityNedYaw(0.0, 0.0, -2.0, 0.0))
    await drone.offboard.start()
    async def until_offboard():
        async for m in drone.telemetry.flight_mode():
            if str(m) == "OFFBOARD":
                return True
    check("offboard through MAVSDK", await asyncio.wait_for(until_offboard(), 10))
    async def until_up():
        async for p in drone.telemetry.position():
            if p.relative_altitude_m > 3.0:
                return p.relative_altitude_m
    up = await asyncio.wait_for(until_up(), 30)
    check("climbed over 3 m under offboard velocity", up > 3.0, up)
    print(json.dumps({"checks": checks}))
    return all(c["ok"] for c in checks)


try:
    ok = asyncio.run(asyncio.wait_for(main(), 90))
except Exception as e:  # a time-out or a refused command: report it
    check("no exception", False, repr(e))
    print(json.dumps({"checks": checks}))
    ok = False
sys.exit(0 if ok else 1)
