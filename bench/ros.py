"""Benchmark of the ROS side (robot_link): what recording costs, how fast the Foxglove stream
goes, how long a goal takes to move the robot on the simulated rosbridge.

Run: ``.venv/bin/python bench/ros.py`` (needs the ``ros`` extra). Prints three tables
(markdown); docs/ros.md keeps them.
"""

from __future__ import annotations

import asyncio
import json
import statistics
import threading
import time
from pathlib import Path

import roslibpy
import websockets

from planner.maps import load_map
from planner.planning.mission import plan_mission
from planner.roadmap import Roadmap
from robot_link.foxglove import LiveChannels
from robot_link.link import goal_message
from robot_link.mcap_file import mcap_bytes
from robot_link.messages import POSE_STAMPED, pose_stamped
from robot_link.recording import Topic, run_recording
from robot_link.sim_bridge import SimBridge
from robot_sim import simulate

LAB = Path(__file__).resolve().parent.parent / "maps" / "lab"


def recording_table() -> None:
    roadmap = Roadmap.load(LAB / "lab.roadmap.json")
    occupancy = load_map(LAB / "lab.yaml")
    plan = plan_mission(roadmap, "G F q2 & G F q4 & G F q5")
    print("| loops | simulated s | messages | record + write ms | ms per simulated s | bytes per simulated s |")
    print("|---|---|---|---|---|---|")
    for loops in (1, 5, 20):
        run = simulate(roadmap, plan, occupancy_map=occupancy, loops=loops)
        began = time.perf_counter()
        recording = run_recording(roadmap, run, occupancy)
        data = mcap_bytes(recording)
        ms = (time.perf_counter() - began) * 1e3
        print(f"| {loops} | {run.duration:.1f} | {len(recording.samples)} | {ms:.0f} | {ms / run.duration:.2f} | "
              f"{len(data) / run.duration:.0f} |")


async def _receive(port: int, count: int) -> float:
    """Subscribe to /robot/pose with a plain client; seconds until ``count`` messages came."""
    async with websockets.connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"]) as ws:
        while True:
            message = json.loads(await ws.recv())
            if message["op"] == "advertise":
                channel = next(c for c in message["channels"] if c["topic"] == "/robot/pose")
                await ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": channel["id"]}]}))
                break
        await asyncio.sleep(0.5)
        began, got = None, 0
        while got < count:
            frame = await ws.recv()
            if isinstance(frame, bytes):
                began = began or time.perf_counter()
                got += 1
        return time.perf_counter() - began


def foxglove_table(count: int = 5000) -> None:
    live = LiveChannels(port=0)
    topic = Topic("/robot/pose", POSE_STAMPED)
    message = pose_stamped(1.0, 2.0, 0.5, 3.0)
    began = time.perf_counter()
    for _ in range(count):
        live.publish(topic, message)
    publish = time.perf_counter() - began

    async def both() -> float:
        receiving = asyncio.create_task(_receive(live.port, count))
        await asyncio.sleep(1.0)
        for _ in range(count):
            live.publish(topic, message)
            await asyncio.sleep(0)
        return await receiving

    received = asyncio.run(both())
    live.close()
    print("| what | messages | seconds | messages per second |")
    print("|---|---|---|---|")
    print(f"| publish (serialize + log), no client | {count} | {publish:.3f} | {count / publish:,.0f} |")
    print(f"| publish → a plain websockets client | {count} | {received:.3f} | {count / received:,.0f} |")


def latency_table(goals: int = 6) -> None:
    roadmap = Roadmap.load(LAB / "lab.roadmap.json")
    bridge = SimBridge(roadmap, load_map(LAB / "lab.yaml"), speed=4.0)
    bridge.start()
    ros = roslibpy.Ros("127.0.0.1", bridge.port)
    ros.run()
    client = roslibpy.ActionClient(ros, "/navigate_through_poses", "nav2_msgs/action/NavigateThroughPoses")
    targets = [roadmap.node("q1"), roadmap.node("q0")]
    delays = []
    for i in range(goals):
        node = targets[i % 2]
        before = len(bridge.moved_at)
        done = threading.Event()
        sent = time.monotonic()
        client.send_goal(roslibpy.Goal(goal_message("navigate_through_poses", [(node.x, node.y, 0.0)], "humble", 0.0)),
                         lambda r: done.set(), lambda f: None, lambda e: done.set())
        done.wait(60)
        delays.append((bridge.moved_at[before][1] - sent) * 1e3)
    ros.close()
    bridge.stop()
    print("| goals | median ms | max ms | physics tick ms |")
    print("|---|---|---|---|")
    print(f"| {goals} | {statistics.median(delays):.1f} | {max(delays):.1f} | 20 |")


if __name__ == "__main__":
    print("## Recording a simulated run as MCAP\n")
    recording_table()
    print("\n## The Foxglove stream\n")
    foxglove_table()
    print("\n## Goal to motion on the simulated rosbridge (roslibpy send → the robot's first move)\n")
    latency_table()
