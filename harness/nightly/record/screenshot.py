"""Photographs of a recording in rerun's real viewer, one PNG per tab, with no display.

``screenshot(path, out)`` starts the native viewer binary that ships in the rerun-sdk wheel
(``rerun_cli/rerun``) with ``--headless`` (an offscreen window rendered by wgpu: with no GPU,
Mesa's software Vulkan driver llvmpipe, apt ``mesa-vulkan-drivers libvulkan1``), drives it
through ``rerun viewer-mcp`` (the viewer's own control protocol, JSON-RPC over stdio), and for
each tab (nested tabs too) sets the Tabs container's ``active_tab`` in the blueprint, waits for
frames to render and saves the viewer's screenshot. The viewer opens the file exactly as
``rerun FILE.rrd`` does, through its catalog. Both processes are ended when done.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import os
import re
import socket
import subprocess
import time
from collections.abc import Sequence
from pathlib import Path

from harness.errors import BadInput

__all__ = ["Shot", "screenshot", "viewer_binary"]

#: How long the viewer may take to start and load a file, and to render one tab [s]: a
#: software renderer on a shared machine is slow; this is an order of magnitude above what
#: the README's screenshot figure measured, so only a viewer that hangs reaches it.
_LOAD_TIMEOUT_S = 120.0
_TAB_FRAMES = 30
#: Polls (1 s apart) a recording with views but no timeline must last before it counts as
#: loaded: a file of static data only never shows a timeline, and a local file of a few hundred
#: kB loads in well under these 3 s.
_STATIC_POLLS = 3


@dataclasses.dataclass(frozen=True)
class Shot:
    """One screenshot.

    Parameters
    ----------
    tab : str
        The tab's path of names, e.g. ``"Matrices / mujoco"``.
    path : Path
        The PNG written.
    """

    tab: str
    path: Path


def viewer_binary() -> Path:
    """The native viewer shipped in the rerun-sdk wheel (not the Python wrapper, whose child
    survives a kill)."""
    spec = importlib.util.find_spec("rerun_cli")
    if spec is None or not spec.submodule_search_locations:
        raise BadInput("crosscheck screenshot: the rerun-sdk wheel's viewer (rerun_cli) is "
                       "not installed")
    return Path(next(iter(spec.submodule_search_locations))) / "rerun"


class _Mcp:
    """A minimal JSON-RPC client of ``rerun viewer-mcp`` over its stdin/stdout."""

    def __init__(self, binary: Path, endpoint: str, log) -> None:
        self.process = subprocess.Popen([str(binary), "viewer-mcp", "--endpoint", endpoint],
                                        stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                        stderr=log, text=True)
        self.count = 0
        self.request("initialize", {"protocolVersion": "2024-11-05", "capabilities": {},
                                    "clientInfo": {"name": "crosscheck", "version": "1"}})
        self._send({"jsonrpc": "2.0", "method": "notifications/initialized"})

    def _send(self, message: dict) -> None:
        self.process.stdin.write(json.dumps(message) + "\n")
        self.process.stdin.flush()

    def request(self, method: str, params: dict) -> dict:
        self.count += 1
        self._send({"jsonrpc": "2.0", "id": self.count, "method": method, "params": params})
        while True:
            line = self.process.stdout.readline()
            if not line:
                raise RuntimeError(f"viewer-mcp closed its output during {method}")
            reply = json.loads(line)
            if reply.get("id") == self.count:
                return reply

    def call(self, tool: str, **arguments) -> str:
        """Call one tool; its text result (raises on a tool error)."""
        reply = self.request("tools/call", {"name": tool, "arguments": arguments})
        if "error" in reply:
            raise RuntimeError(f"{tool}: {reply['error']}")
        result = reply["result"]
        text = "".join(c.get("text", "") for c in result.get("content", []))
        if result.get("isError"):
            raise RuntimeError(f"{tool}: {text[:500]}")
        return text


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _tabs(blueprint: dict) -> list[tuple[str, list[tuple[str, str]]]]:
    """Every leaf tab: its name path and the (Tabs container, active content) to set."""
    def name(ref: str) -> str:
        entry = blueprint.get("/" + ref, {})
        part = entry.get("ContainerBlueprint") or entry.get("ViewBlueprint") or {}
        return part.get("display_name", ref.split("/")[0])

    def walk(ref: str, names: list[str], sets: list) -> list:
        part = blueprint.get("/" + ref, {}).get("ContainerBlueprint", {})
        if part.get("container_kind") != "Tabs":
            return [(" / ".join(names), sets)]
        out = []
        contents = part.get("contents", [])
        for child in [contents] if isinstance(contents, str) else contents:  # one: unwrapped
            out += walk(child, [*names, name(child)], [*sets, (ref, child)])
        return out

    root = blueprint["/viewport"]["ViewportBlueprint"]["root_container"]
    return walk(f"container/{root}", [], [])


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "tab"


def screenshot(path: str | Path, out: str | Path, *, width: int = 1600, height: int = 1000,
               time_s: float | None = None, only: Sequence[str] | None = None) -> list[Shot]:
    """Open ``path`` in the real viewer, headless, and write one PNG per tab into ``out``.

    Parameters
    ----------
    path : str or Path
        An ``.rrd`` file.
    out : str or Path
        Folder for the PNGs (created), named ``NN-<tab>.png``.
    width, height : int
        Window size [logical points].
    time_s : float or None
        Where to put the time cursor [s]; None leaves it where the viewer puts it (the end).
    only : sequence of str or None
        Only the tabs whose name path contains one of these (case-insensitive); all if None.

    Returns
    -------
    list of Shot

    Raises
    ------
    BadInput
        If ``path`` is not a file or the viewer binary is missing.
    RuntimeError
        If the viewer does not start, load the file or take a screenshot in time.
    """
    path, out = Path(path).resolve(), Path(out).resolve()
    if not path.is_file():
        raise BadInput(f"crosscheck screenshot: {path}: no such file")
    out.mkdir(parents=True, exist_ok=True)
    binary = viewer_binary()
    port = _free_port()
    env = {**os.environ, "RERUN_TELEMETRY_ENABLED": "false"}
    env.pop("DISPLAY", None)
    with open(out / "viewer.log", "w", encoding="utf-8") as log:
        viewer = subprocess.Popen([str(binary), "--headless", "--port", str(port),
                                   "--window-size", f"{width}x{height}", str(path)],
                                  stdout=log, stderr=subprocess.STDOUT, env=env, cwd=out)
        mcp = None
        try:
            mcp = _Mcp(binary, f"http://127.0.0.1:{port}", log)
            store = _connect(mcp, viewer)
            if time_s is not None:
                mcp.call("rerun_set_time_cursor", store_id=store,
                         time={"time": int(round(time_s * 1e9))},
                         play_state="PLAY_STATE_PAUSED")
            blueprint = json.loads(json.loads(mcp.call("rerun_get_blueprint",
                                                       recording={"store_id": store}))["json"])
            shots = []
            for k, (tab, sets) in enumerate(_tabs(blueprint)):
                if only and not any(o.lower() in tab.lower() for o in only):
                    continue
                change = {f"/{ref}": {"ContainerBlueprint": {"active_tab": child}}
                          for ref, child in sets}
                mcp.call("rerun_set_blueprint", json=json.dumps(change), mode="partial",
                         recording={"store_id": store})
                mcp.call("wait_for", min_steps=_TAB_FRAMES, timeout_secs=60)
                png = out / f"{k:02d}-{_slug(tab)}.png"
                mcp.call("rerun_save_screenshot", file_path=str(png), max_size=0)
                shots.append(Shot(tab, png))
            return shots
        finally:
            for process in (mcp.process if mcp else None, viewer):
                if process is not None and process.poll() is None:
                    process.terminate()
                    try:
                        process.wait(timeout=10)
                    except subprocess.TimeoutExpired:
                        process.kill()


def _connect(mcp: _Mcp, viewer: subprocess.Popen) -> str:
    """Connect to the viewer and wait for the recording to load; its store id."""
    deadline = time.monotonic() + _LOAD_TIMEOUT_S
    untimed = 0
    while True:
        if viewer.poll() is not None:
            raise RuntimeError(f"the viewer exited with status {viewer.returncode}")
        try:
            mcp.call("rerun_connect")
            # the state's JSON may be followed by further text (the viewer's notes on views)
            state, _ = json.JSONDecoder().raw_decode(mcp.call("rerun_get_state"))
            everything = state.get("recordings", []) if state.get("views") else []
            recordings = [r for r in everything if r.get("timelines")]
            if recordings:
                return recordings[0]["store_id"]
            untimed = untimed + 1 if everything else 0
            if untimed >= _STATIC_POLLS:  # static data only (frequency.rrd): no timeline
                return everything[0]["store_id"]
        except RuntimeError:
            pass
        if time.monotonic() > deadline:
            raise RuntimeError(f"the viewer did not load the recording in {_LOAD_TIMEOUT_S} s")
        time.sleep(1.0)
