# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
bringup: start the artplan graph as separate processes and supervise them.

ros2 launch is not installable here, so this small supervisor plays its part.
It reads the same launch file (launch/artplan.launch.yaml, through
artplan_ros.launch_file) and starts its nodes world, vision, planner and
recognizer (and the recorder with `--record`; the Foxglove live view with
`--live`, which is not in the launch file, composed into the world's process:
`world --compose live`, unless `--live-process`) as separate processes, each with
the launch file's parameters and remaps, then bringup's own parameter files,
the namespace and the domain id; forwards SIGINT/SIGTERM to them; stops every
child (SIGTERM, then SIGKILL after `--stop-timeout`; the nodes, signalled at once,
leave the DDS graph one at a time by themselves: common.leaving_graph, a Fast DDS
2.14 hang); and exits 0. A child that
dies is reported by name with its exit code (exit 1, or 2 when a child refused
its parameters); a child named in `--respawn` is started again instead. When
the planner has finished its scenario file (it exits 0) the graph is done: the
others are stopped (the recorder last, so the bag holds everything) and
bringup exits 0, or EXIT_KILLED_AT_STOP (3) when a node had to be killed at the
stop (it hung: the run's data may still be complete, graph.py checks them).

Parameter files and `-p` overrides are checked before any node starts: a name
no node would read is a warning naming the closest known name
(params_file.check_files); with `--strict` (or `strict_params: true`) an error.

    bringup [--launch-file F] [NAME:=VALUE ...]   # launch arguments, as for ros2 launch
            [--params-file F] [--namespace /robot1] [--domain-id 7] [--record]
            [--live [--live-port 8765] [--live-process]]
            [--run-name NAME] [--bag-dir bags] [--log-dir DIR] [-p name:=value ...] [--strict]
            [--ros-args ...]   # passed on to every child
"""

from __future__ import annotations

import argparse
import ctypes
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from artplan_ros.launch_file import (default_launch_file, LaunchFileError, NodeSpec, read_launch,
                                     write_values_file)
from artplan_ros.lean_imports import one_blas_thread
from artplan_ros.nodes.startup_trace import mark

#: the nodes bringup starts unless --nodes says otherwise (the recorder: with --record)
GRAPH = ('recognizer', 'world', 'vision', 'planner')
#: the node whose process --live composes the live view into (common.compose_guests)
LIVE_HOST = 'world'
#: the option of a node program naming the nodes composed into it (common.COMPOSE_OPTION; not
#: imported from there: bringup does not import rclpy)
COMPOSE_OPTION = '--compose'
PACKAGE = 'artplan_ros'
#: exit code: the graph finished, but a node did not stop and was killed (graph.py: data complete?)
EXIT_KILLED_AT_STOP = 3
_PR_SET_PDEATHSIG = 1
#: Fast DDS reads its default participant profile from the file this variable names
PROFILES_ENV = 'FASTRTPS_DEFAULT_PROFILES_FILE'
#: the graph's discovery profile (more and longer initial announcements), share/ or the source tree
DISCOVERY_PROFILE = ('config', 'fastdds_discovery.xml')


def _child_setup() -> None:  # runs in the child before exec
    os.setpgid(0, 0)             # own process group: a terminal's Ctrl-C reaches bringup only
    try:                         # and the child dies with bringup even if bringup is SIGKILLed
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    except Exception:  # noqa: BLE001 - best effort
        pass


class Child:
    """One node process."""

    def __init__(self, name: str, argv: list[str], env: dict, log_dir: Path | None):
        self.name, self.argv, self.env, self.log_dir = name, argv, env, log_dir
        self.proc: subprocess.Popen | None = None
        self.starts = 0

    def start(self) -> None:
        out = None
        if self.log_dir is not None:
            out = open(self.log_dir / f'{self.name}.log', 'ab')
        self.proc = subprocess.Popen(
            self.argv,
            env=self.env,
            stdout=out,
            stderr=subprocess.STDOUT if out else None,
            stdin=subprocess.DEVNULL,
            preexec_fn=_child_setup,
        )
        if out is not None:
            out.close()
        self.starts += 1

    def poll(self) -> int | None:
        return None if self.proc is None else self.proc.poll()

    def signal(self, sig: int) -> None:
        if self.proc is not None and self.proc.poll() is None:
            try:
                self.proc.send_signal(sig)
            except ProcessLookupError:
                pass


def parse_args(argv: list[str]) -> tuple[argparse.Namespace, list[str]]:
    ros_args: list[str] = []
    if '--ros-args' in argv:
        i = argv.index('--ros-args')
        argv, ros_args = argv[:i], argv[i + 1:]
    ap = argparse.ArgumentParser(prog='bringup', description=__doc__.strip().split('\n\n')[0])
    ap.add_argument('launch_args', nargs='*', metavar='NAME:=VALUE',
                    help='launch arguments of the launch file (as for ros2 launch)')
    ap.add_argument('--launch-file', default=None,
                    help='ROS 2 YAML launch file (default '
                         'share/artplan_ros/launch/artplan.launch.yaml)')
    ap.add_argument('--params-file', action='append', default=[],
                    help="parameter YAML for every node, after the launch file's (repeatable)")
    ap.add_argument('--namespace', default='', help='namespace of the whole graph, e.g. /robot1 '
                    '(the launch argument `namespace`)')
    ap.add_argument('--domain-id', type=int, default=None,
                    help='ROS_DOMAIN_ID of the graph (0..232)')
    ap.add_argument('--record', action='store_true', help='also start the recorder')
    ap.add_argument('--live', action='store_true',
                    help='also start the live node (Foxglove WebSocket server)')
    ap.add_argument('--live-port', type=int, default=None,
                    help="the live node's port (default 8765)")
    ap.add_argument('--live-process', action='store_true',
                    help='with --live: run the live node as a process of its own, not composed '
                         "into the world's")
    ap.add_argument('--run-name', default='', help='recorder bag folder name')
    ap.add_argument('--bag-dir', default='', help='recorder bag parent folder')
    ap.add_argument('--nodes', default=','.join(GRAPH),
                    help='comma-separated nodes of the launch file to start (node `name`s)')
    ap.add_argument('--log-dir', default='', help="write each child's output to <dir>/<name>.log")
    ap.add_argument('--respawn', default='', help='comma-separated nodes to restart if they die')
    ap.add_argument('--stop-timeout', type=float, default=5.0,
                    help='seconds before SIGKILL on stop')
    ap.add_argument('--keep-running', action='store_true',
                    help='do not stop the graph when the planner has finished its scenario file')
    ap.add_argument('-p', '--param', action='append', default=[], metavar='NAME:=VALUE',
                    help='parameter override for every node')
    ap.add_argument('--strict', action='store_true',
                    help='a parameter name no node declares is an error (exit 2), not a warning')
    args = ap.parse_intermixed_args(argv)      # launch arguments may stand between options
    return args, ros_args


def parse_overrides(items: list[str]) -> dict:
    """`-p name:=value` items -> {name: value} (values parsed as YAML, as rcl does)."""
    import yaml

    values = {}
    for item in items:
        if ':=' not in item:
            raise SystemExit(f'bringup: error: -p {item!r} is not NAME:=VALUE')
        k, v = item.split(':=', 1)
        values[k.strip()] = yaml.safe_load(v) if v.strip() else ''
    return values


def write_overrides(per_node: dict[str, dict]) -> Path:
    """
    Override as a params file with a `/**/<node>:` section per node, passed last.

    A plain `-p` would lose to the `/**/<node>:` keys of the parameter file (rcl
    prefers the node-specific entry), so the overrides are node-specific too.
    """
    import yaml

    doc = {f'/**/{n}': {'ros__parameters': dict(v)} for n, v in per_node.items() if v}
    path = _temp_file('overrides')
    with open(path, 'w', encoding='utf-8') as fh:
        yaml.dump(doc, fh, Dumper=_no_aliases_dumper())
    return path


_TEMP_FILES: list[Path] = []


def _temp_file(what: str) -> Path:
    """Return a temporary .yaml file, removed when bringup ends."""
    import tempfile

    fd, path = tempfile.mkstemp(prefix=f'artplan-bringup-{what}-', suffix='.yaml')
    os.close(fd)
    _TEMP_FILES.append(Path(path))
    return Path(path)


def _no_aliases_dumper():
    import yaml

    class NoAliases(yaml.SafeDumper):
        def ignore_aliases(self, data):  # rcl's YAML parser refuses anchors/aliases
            return True
    return NoAliases


def launch_arguments(args) -> dict[str, str]:
    """Return the NAME:=VALUE launch arguments, with --namespace as the argument `namespace`."""
    values = {}
    for item in args.launch_args:
        if ':=' not in item:
            raise SystemExit(f'bringup: error: launch argument {item!r} is not NAME:=VALUE')
        k, v = item.split(':=', 1)
        values[k.strip()] = v
    if args.namespace:
        values['namespace'] = args.namespace
    return values


def check_params(files: list[str], overrides: dict, strict: bool) -> None:
    """Warn (stderr) about parameter names no node would read; SystemExit(2) with --strict."""
    from artplan_ros.nodes.params_file import check_files

    warnings, strict_in_files = check_files(files, overrides)
    strict = strict or strict_in_files
    for w in warnings:
        print(f"[bringup] {'error' if strict else 'warning'}: {w}", file=sys.stderr, flush=True)
    if warnings and strict:
        raise SystemExit(2)


def discovery_env(env: dict) -> dict:
    """
    Return `env` with the graph's Fast DDS discovery profile, unless it names a profile already.

    The nodes start at the same moment; with Fast DDS's default announcements a
    participant often learned of another only 2-3 s later (config/fastdds_discovery.xml
    says why). A user's own FASTRTPS_DEFAULT_PROFILES_FILE is kept as it is.
    """
    if PROFILES_ENV in env:
        return env
    from artplan_ros.share import share_file

    profile = share_file(*DISCOVERY_PROFILE)
    return env if profile is None else {**env, PROFILES_ENV: str(profile)}


def build_children(args, ros_args: list[str]) -> list[Child]:
    env = discovery_env(dict(os.environ))
    if args.domain_id is not None:
        if not 0 <= args.domain_id <= 232:
            raise SystemExit(
                f'bringup: error: --domain-id {args.domain_id} is out of range 0..232')
        env['ROS_DOMAIN_ID'] = str(args.domain_id)
    files = args.params_file
    for f in files:
        if not Path(f).is_file():
            raise SystemExit(f'bringup: error: parameter file {f} does not exist')
    try:
        launch_path = Path(args.launch_file) if args.launch_file else default_launch_file()
        specs = {s.name: s for s in read_launch(launch_path, launch_arguments(args))}
    except LaunchFileError as exc:
        raise SystemExit(f'bringup: error: {exc}') from None
    for spec in specs.values():
        if spec.pkg != PACKAGE:
            raise SystemExit(f"bringup: error: {launch_path}: node '{spec.name}' is from package "
                             f"'{spec.pkg}'; bringup starts {PACKAGE} executables only")
        for p in spec.params:
            if isinstance(p, Path) and not p.is_file():
                raise SystemExit(f'bringup: error: {launch_path}: parameter file {p} of node '
                                 f"'{spec.name}' does not exist")
    names = [n.strip() for n in args.nodes.split(',') if n.strip()]
    unknown = [n for n in names if n not in specs]
    if unknown:
        raise SystemExit(
            f'bringup: error: unknown node(s) {unknown}; the launch file has {list(specs)}')
    if args.record and 'recorder' not in names:
        if 'recorder' not in specs:
            raise SystemExit(f"bringup: error: --record, but {launch_path} has no node 'recorder'")
        names.append('recorder')
    if args.live and 'live' not in specs:
        # the live view is an extra of bringup's, not in the launch file (ros2 launch starts
        # the graph without it): it gets the planner's namespace and parameter files
        base = specs.get('planner') or next(iter(specs.values()))
        specs['live'] = NodeSpec(PACKAGE, 'live', 'live', base.namespace,
                                 [p for p in base.params if isinstance(p, Path)])
    if args.live and 'live' not in names:
        names.append('live')
    order = list(specs)
    names.sort(key=order.index)                     # the launch file's order (recorder first)
    log_dir = Path(args.log_dir) if args.log_dir else None
    if log_dir is not None:
        log_dir.mkdir(parents=True, exist_ok=True)
    common = parse_overrides(args.param)
    check_params(files, common, args.strict)
    common.pop('strict_params', None)
    per_node = {n: dict(common) for n in names}
    if 'recorder' in per_node:
        if args.run_name:
            per_node['recorder']['run_name'] = args.run_name
        if args.bag_dir:
            per_node['recorder']['bag_dir'] = args.bag_dir
    if 'live' in per_node and args.live_port is not None:
        per_node['live']['live_port'] = int(args.live_port)
    if args.record and 'planner' in per_node:
        per_node['planner']['wait_for_recorder'] = True
    if args.live and 'planner' in per_node:       # the live view sees the whole run
        per_node['planner']['wait_for_live'] = True
    overrides = write_overrides(per_node) if any(per_node.values()) else None
    # the live view runs in the world's process (composition) unless --live-process
    host = LIVE_HOST if 'live' in names and not args.live_process and LIVE_HOST in names else None
    if host is not None:
        names.remove('live')
    children = []
    for name in names:
        spec = specs[name]
        values = write_values_file(spec, _temp_file(f'{name}-launch-params'))
        if name == host:
            guest = specs['live']
            argv = [sys.executable, '-m', f'{PACKAGE}.nodes.{spec.exec}', COMPOSE_OPTION, 'live',
                    '--ros-args', *spec.ros_args(values, target=spec.exec),
                    *guest.ros_args(write_values_file(guest, _temp_file('live-launch-params')),
                                    target=guest.exec)]
        else:
            argv = [sys.executable, '-m', f'{PACKAGE}.nodes.{spec.exec}',
                    '--ros-args', *spec.ros_args(values)]
        for f in files:
            argv += ['--params-file', str(f)]
        if overrides is not None:
            argv += ['--params-file', str(overrides)]
        argv += ros_args
        children.append(Child(name, argv, env, log_dir))
    return children


def supervise(children: list[Child], args) -> int:
    stop_sig: list[int] = []

    def on_signal(signum, _frame):
        stop_sig.append(signum)

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    respawn = {n.strip() for n in args.respawn.split(',') if n.strip()}
    ns = args.namespace if not args.namespace or args.namespace.startswith(
        '/') else '/' + args.namespace
    print(f"[bringup] starting {', '.join(c.name for c in children)} in namespace {ns or '/'} "
          f"(ROS_DOMAIN_ID {children[0].env.get('ROS_DOMAIN_ID', '0') if children else '?'})",
          file=sys.stderr, flush=True)
    for c in children:
        c.start()
    mark('children-started')
    code = 0
    reason = ''
    while not stop_sig:
        time.sleep(0.05)
        finished = False
        for c in children:
            rc = c.poll()
            if rc is None:
                continue
            if c.name == 'planner' and rc == 0 and not args.keep_running:
                finished = True
                reason = 'planner finished its scenarios'
                break
            if c.name in respawn and c.starts < 100:
                print(
                    f"[bringup] node '{c.name}' exited with code {rc}; restarting it",
                    file=sys.stderr,
                    flush=True,
                )
                c.start()
                continue
            what = 'rejected its parameters' if rc == 2 else ('crashed' if rc != 0 else 'exited')
            print(f"[bringup] node '{c.name}' {what} (exit code {rc}); stopping the graph",
                  file=sys.stderr, flush=True)
            code = 2 if rc == 2 else 1
            finished = True
            break
        if finished:
            break
    if stop_sig:
        reason = f'signal {signal.Signals(stop_sig[0]).name}'
    t_stop = time.monotonic()
    stopped = stop_all(
        children,
        args.stop_timeout,
        signal.SIGINT if stop_sig[:1] == [signal.SIGINT] else signal.SIGTERM,
    )
    if reason:
        print(f'[bringup] stopped ({reason}) in {time.monotonic() - t_stop:.2f} s',
              file=sys.stderr, flush=True)
    if code == 0 and stopped != 'ok':
        code = EXIT_KILLED_AT_STOP if stopped == 'killed' else 1
    return code


def stop_all(children: list[Child], timeout: float, sig: int) -> str:
    """
    Stop the nodes, the recorder last.

    Return 'ok' if every child exited 0 (or had already),
    'failed' if one exited with an error, else 'killed' if one had to be killed.
    """
    ok = True
    killed = False
    groups = [[c for c in children if c.name != 'recorder'],
              [c for c in children if c.name == 'recorder']]
    for group in groups:
        for c in group:
            c.signal(sig)
        deadline = time.monotonic() + timeout
        for c in group:
            if c.proc is None:
                continue
            try:
                rc = c.proc.wait(max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                print(f"[bringup] node '{c.name}' did not stop within {timeout:.1f} s; killing it "
                      '(its thread stacks are in its output)', file=sys.stderr, flush=True)
                c.proc.send_signal(signal.SIGUSR1)      # faulthandler: where it hangs
                try:
                    c.proc.wait(0.5)
                except subprocess.TimeoutExpired:
                    pass
                c.proc.kill()
                rc = c.proc.wait()
                killed = True
                continue
            if rc != 0:
                print(f"[bringup] node '{c.name}' exited with code {rc}",
                      file=sys.stderr, flush=True)
                ok = False
    return 'failed' if not ok else ('killed' if killed else 'ok')


def main(argv: list[str] | None = None) -> int:
    mark('imported')
    one_blas_thread()       # the nodes inherit it (their installed scripts import numpy first)
    argv = list(sys.argv[1:] if argv is None else argv)
    args, ros_args = parse_args(argv)
    children = build_children(args, ros_args)
    mark('children-built')
    try:
        return supervise(children, args)
    finally:
        for f in _TEMP_FILES:
            f.unlink(missing_ok=True)


if __name__ == '__main__':
    sys.exit(main())
