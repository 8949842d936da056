"""One robot's autonomous chain, whole in one process (``local``) or cut at its KBI's output
with the two halves in two processes over a Zenoh wire (``task``: PATH, KBI; ``robot``: FRAME,
ROBOT-KIN, ROBOT-JOINTS and the ideal robot).  Prints, as JSON, the robot's joints every tick,
each module's energy and each tick's waves at the wire's end (sent, written); ``--ticks``,
``--lockstep``, ``--stop-after`` (the task side goes silent from that tick on), and the link's
impairment (``--delay-s``, ``--jitter-s``, ``--loss``)."""

import argparse
import json
import time

import numpy as np
import pinocchio as pin

from smart.chains import autonomous
from smart.links import LinkSpec
from smart.links.wire import WireConstants, WireEnd
from smart.network import Network
from smart.port import Role
from smart.tools.scenes import beam_scene, rotz

p = argparse.ArgumentParser()
p.add_argument("role", choices=["local", "task", "robot"])
p.add_argument("--endpoint", default="tcp/127.0.0.1:17447")
p.add_argument("--ticks", type=int, default=800)
p.add_argument("--lockstep", action="store_true")
p.add_argument("--budget-s", type=float, default=0.1)
p.add_argument("--stop-after", type=int, default=-1)
p.add_argument("--delay-s", type=float, default=0.0)
p.add_argument("--jitter-s", type=float, default=0.0)
p.add_argument("--loss", type=float, default=0.0)
args = p.parse_args()

scene = beam_scene(1)
arm = scene.arms[0]
X0 = scene.tool_world(0)
target = pin.SE3(rotz(0.3) @ X0.rotation, X0.translation + np.array([0.1, -0.1, 0.15]))
chain = autonomous(arm, target_W=target, duration_s=1.0)
path, kbi, frame, kin, joints = chain.modules
constants = WireConstants(tuple(kbi.down.B), budget_s=args.budget_s, lockstep=args.lockstep)
net = Network()
session = None
if args.role == "local":
    net.build(chain.modules, chain.links)
else:
    from smart.links.zenoh_wire import ZenohWire, open_session

    session = open_session(args.endpoint, listen=args.role == "robot")
    wire = ZenohWire(session, arm.name, task_side=args.role == "task")
    if args.delay_s or args.loss:
        from smart.links.shim import ImpairedWire, Impairment

        wire = ImpairedWire(wire, Impairment(args.delay_s, args.jitter_s, args.loss, seed=len(args.role)))
    if args.role == "task":
        end = WireEnd("wire", Role.UP, wire, constants)
        net.build([path, kbi, end], [chain.links[0], LinkSpec(f"{kbi.name}.down", "wire.end")])
    else:
        end = WireEnd("wire", Role.DOWN, wire, constants, send_after_step=True)
        net.build([end, frame, kin, joints], [LinkSpec("wire.end", f"{frame.name}.world"), *chain.links[2:]])
q, faults, trace = [], [], []
start = time.perf_counter()
for tick in range(args.ticks):
    if not args.lockstep and args.role != "local":  # paced to the wall clock, a tick a millisecond
        time.sleep(max(0.0, start + tick * net.dt_s - time.perf_counter()))
    if args.role == "task" and tick == args.stop_after:
        break  # the task side dies: nothing more goes over the wire
    for ev in net.step():
        faults.append([tick, ev.kind.value, ev.source, ev.value, ev.message])
    if args.role == "robot":
        end.after_step()  # what the robot side did this tick, now
    if args.role != "local":  # the wave this end sent, and the one it wrote
        trace.append([list(end.end.a), list(end.end.b)])
    if args.role != "task":
        scene.step_robots(net.dt_s)
        q.append(list(arm.robot.measure().q))
print(json.dumps({"q": q, "energy": net.module_energy(), "faults": faults, "trace": trace}))
if session is not None:
    session.close()
