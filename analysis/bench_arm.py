"""Arm benchmark: TCP tracking error over seeded random waypoints, IK time per control step, and the
real-time factor of the arm-only simulation (table + UR10-like arm + a 1 kg payload, discrete
integrator, 2 ms steps, 250 Hz control). Step times are CPU times of this process (the machine is
shared); the real-time factor is given in wall and CPU time. Prints its figures. Usage::

    python analysis/bench_arm.py [--seed 0] [--waypoints 30] [--payload-kg 1.0] [--world-waypoints 4]

Last, the arm alone (no hand) tracks a few waypoints 0.3 m above a seeded routing world with its
flex cable, for the real-time factor of the heavy scene.
"""

from __future__ import annotations

import argparse
import math
import time

import mujoco
import numpy as np

from nailkit.sim.arm import ARM_PREFIX, add_arm
from nailkit.routing_world.arm_control import ArmTracker, arm_scene, settled, track
from nailkit.sim.control import step_until
from nailkit.sim.health import compile_spec, ensure_healthy
from nailkit.routing_world.ik import ArmKinematics, home_pose
from nailkit.routing_world.scenario import Scenario, Workspace
from nailkit.routing_world.world import world_spec


def random_waypoints(seed: int, count: int, workspace: Workspace = Workspace()) -> list[tuple[tuple, float]]:
    """``count`` TCP targets inside the workspace, 0.02-0.3 m above the table, random yaws (seeded)."""
    rng = np.random.default_rng(seed)
    return [((float(rng.uniform(*workspace.x_range_m)), float(rng.uniform(*workspace.y_range_m)),
              float(rng.uniform(0.02, 0.3))), float(rng.uniform(-math.pi, math.pi))) for _ in range(count)]


def percentiles(values, unit: str, scale: float = 1.0) -> str:
    v = np.asarray(values) * scale
    return f"median {np.median(v):.3f}, p95 {np.percentile(v, 95):.3f}, max {v.max():.3f} {unit}"


def bench_in_routing_world(seed: int, count: int) -> None:
    """The arm (no hand) in a seeded routing world with its flex cable: tracking error and real-time factor."""
    kin = ArmKinematics()
    home = home_pose(kin)
    spec = world_spec(Scenario(seed=seed), parts=[lambda s: add_arm(s, q_home=home)])
    model = compile_spec(spec, "routing world with the arm")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(ARM_PREFIX + "home").id)
    mujoco.mj_forward(model, data)
    tracker = ArmTracker(model, kin)
    waypoints = [((x, y, 0.3), yaw) for (x, y, _), yaw in random_waypoints(seed, count)]
    started, started_cpu = time.perf_counter(), time.process_time()
    errors = track(model, data, tracker, waypoints, timeout_s=20.0)
    wall, cpu = time.perf_counter() - started, time.process_time() - started_cpu
    print(
        f"routing world seed {seed} (nv {model.nv}, flex cable, no hand), {count} waypoints at 0.3 m: settled error "
        f"max {max(e.position_m for e in errors) * 1e3:.3f} mm, "
        f"{math.degrees(max(e.orientation_rad for e in errors)):.3f} deg; "
        f"simulated {data.time:.1f} s in {wall:.1f} s wall ({cpu:.1f} s CPU): real-time factor {data.time / wall:.2f} "
        "wall, "
        f"{data.time / cpu:.2f} CPU"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--waypoints", type=int, default=30)
    parser.add_argument("--payload-kg", type=float, default=1.0)
    parser.add_argument("--world-waypoints", type=int, default=4, help="waypoints in the routing world (0: skip)")
    args = parser.parse_args()

    model, data, kin = arm_scene(args.payload_kg)
    tracker = ArmTracker(model, kin)
    steps = tracker.steps_per_control(model)
    limit = np.array(kin.max_speed_rad_s)
    settled_pos, settled_rot, settle_times, path_errors, lags, ik_times, start_times = [], [], [], [], [], [], []
    peak_speed = np.zeros(6)
    physics_cpu = 0.0
    started, started_cpu = time.perf_counter(), time.process_time()
    clock = {"count": 0, "tick": 0.0, "ref_pos": None, "first": True}

    def control() -> None:  # before each physics step: the tracker at the start of each control period
        if clock["count"] % steps == 0:
            tick = time.process_time()
            tracker.control(model, data)
            (start_times if clock["first"] else ik_times).append(time.process_time() - tick)
            clock["first"], clock["ref_pos"] = False, kin.site_pose(tracker.q_ref)[0]
        clock["count"] += 1
        clock["tick"] = time.process_time()

    def observe() -> None:  # after each physics step: its time, and the tracking at the end of each period
        nonlocal physics_cpu, peak_speed
        physics_cpu += time.process_time() - clock["tick"]
        if clock["count"] % steps == 0:
            peak_speed = np.maximum(peak_speed, np.abs(tracker.joint_speed(data)))
            path_errors.append(float(np.linalg.norm(kin.site_pose(tracker.q_measured)[0] - clock["ref_pos"])))
            lags.append(float(tracker.lag_rad.max()))

    for pos, yaw in random_waypoints(args.seed, args.waypoints):
        tracker.set_target(pos, yaw)
        t0 = data.time
        clock["count"], clock["first"] = 0, True
        stepped = step_until(model, data, "arm benchmark", until=lambda: settled(tracker, data), duration_s=20.0,
                             check_every=steps, before_step=control, after_step=observe)
        if not stepped.met:
            raise SystemExit(f"waypoint {pos} not settled after 20 s")
        error = tracker.error()
        settled_pos.append(error.position_m)
        settled_rot.append(error.orientation_rad)
        settle_times.append(data.time - t0)
    wall, cpu = time.perf_counter() - started, time.process_time() - started_cpu
    ensure_healthy(model, data, "arm benchmark")

    print(f"arm benchmark: {args.waypoints} random waypoints (seed {args.seed}), payload {args.payload_kg} kg "
          f"(not gravity-compensated), {model.opt.timestep * 1e3:.0f} ms steps, "
          f"{tracker.settings.control_rate_hz:.0f} Hz control")
    print(f"settled TCP position error: {percentiles(settled_pos, 'mm', 1e3)}")
    print(f"settled TCP orientation error: {percentiles(settled_rot, 'deg', 180 / math.pi)}")
    print(f"time to settle per waypoint: {percentiles(settle_times, 's')}")
    print(f"TCP path-following error (simulated vs IK reference, while moving): {percentiles(path_errors, 'mm', 1e3)}")
    print(f"joint lag behind the reference: {percentiles(lags, 'mrad', 1e3)}")
    print(f"peak joint speed / limit: {np.round(peak_speed / limit, 3).tolist()}")
    print(f"IK + control time per control step: {percentiles(ik_times, 'ms', 1e3)} "
          f"(mean {np.mean(ik_times) * 1e3:.3f} ms, {len(ik_times)} steps)")
    print(
        f"first control step of a segment (with the offline IK of its end pose): {percentiles(start_times, 'ms', 1e3)}"
    )
    print(
        f"simulated {data.time:.1f} s in {wall:.1f} s wall ({cpu:.1f} s CPU): real-time factor {data.time / wall:.1f} "
        f"wall, {data.time / cpu:.1f} CPU with IK and bookkeeping, {data.time / physics_cpu:.1f} CPU physics only"
    )
    if args.world_waypoints:
        bench_in_routing_world(args.seed + 1, args.world_waypoints)


if __name__ == "__main__":
    main()
