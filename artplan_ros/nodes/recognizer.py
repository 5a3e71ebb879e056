# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""
recognizer: the robot's experience (core.Experience: shadowed fuzzy ART + plan library + k).

Serves `classify` (recall: the ART network classifies the structure view and,
in working mode, keeps learning; the class's stored plan comes back) and
`commit_episode` (the episode's plan is offered to the plan library and k is
updated), and publishes each `recognition` right after its classify answer is
out (a one-shot timer: the planner's next move waits for the answer, nobody for
the topic). One Experience is shared by every
robot that calls it; the single-threaded executor serialises the requests.

A repeated request of the same robot and episode (a planner retry after a lost
answer) gets the cached answer, so the network never learns one view twice.
With `knowledge_file` set, the experience is loaded at start (a refused file
stops the node with exit code 2 and is never overwritten), the file is locked
against a second writer (core/persistence.KnowledgeLock: a locked file stops
the node with exit code 2 naming the holder) and kept current after each
commit by a journal record written before the answer (core/journal.py; the
whole file at a knowledge switch, at shutdown and when the journal has grown
larger than the file); a save that fails goes to `knowledge_fallback` and is logged
("knowledge not saved: FILE: ERROR; kept in FALLBACK"), graph.py turns it into
the run's exit 1.

The ticket protocol (core/ledger.py, docs/architecture.md): a classify answer
carries a ticket; a commit must present it (same run, robot, phase, episode,
the ticket's class, a path no shorter than start->goal's Manhattan distance)
or is refused with the reason, logged once; a commit of an episode already
committed gets the first answer and counts nothing. `resume` tells a restarted
planner what its run has committed and hands back its random generator state.
"""

from __future__ import annotations

from artplan_ros.nodes._signals import install_early

if __name__ == '__main__':
    install_early()     # before the slow imports: a signal now still gives exit 0

import gc  # noqa: I100 (after install_early on purpose)
import inspect
from pathlib import Path
import sys
import threading

from artplan_msgs.msg import Recognition as RecognitionMsg
from artplan_msgs.srv import Classify, CommitEpisode, Resume, SwitchKnowledge
from artplan_ros.convert import (MAX_GRID_SIDE, msg_to_plan, occupancy_to_grid, plan_to_msg,
                                 recognition_to_msg)
from artplan_ros.core.ledger import COMMIT_PENDING
from artplan_ros.lean_imports import skip_idle_coverage
from artplan_ros.nodes.common import (ArtNode, BadInput, init_ros, Param, QOS_REPORT,
                                      startup_failed, StartupError, stop_on_signals)
from artplan_ros.nodes.isolation import RUN_ID_PARAM, RunGuard, ThrottledLog
from artplan_ros.nodes.startup_trace import mark
import rclpy
from rclpy.executors import ExternalShutdownException

#: ShadowedART keyword arguments: description and range (the constructor checks the rest,
#: e.g. the open interval of shadow_decay, and a refusal stops the node with exit code 2)
ART_RANGES = {
    'rho': (0.0, 1.0, 'similarity coefficient (vigilance) rho: T >= rho triggers a neuron (step '
                      '11)'),
    'beta': (0.0, 1.0, 'learning rate beta of the triggered neuron (eqs. 11-14), in (0, 1]'),
    'c_max': (1, 100000, 'C_max: most cluster centres the initiation (CCS, eqs. 3-5) seeks'),
    'shadow_depth': (0, 64, 'depth in cells of the shadowed hidden layer X -> X*'),
    'shadow_decay': (0.0, 1.0, 'decay of the shadow per cell, in (0, 1)'),
    'first_centre': (None, None, "first CCS centre: 'min' or 'max' density"),
    'update': (None, None, "weight update: 'text' (toward X* at rate beta) or 'printed' (eqs. "
                           '11-13)'),
    'shadow_metric': (None, None, 'distance of the shadow: chessboard, taxicab or euclidean'),
    'polarity': (None, None, "cells the shadow falls around: 'minority' (obstacle or free, "
                             'whichever '
                             "is rarer) or 'obstacle'"),
    'registration': (None, None, "'none' (the paper) or 'centroid': centre each structure before "
                                 'shadowing, so translated structures match (beyond the paper)'),
}


def experience_params() -> list[Param]:
    """
    Return the Experience keywords as parameters: knowledge_reading + the ShadowedART ones.

    Read from core/art.py's signature once per version of the code (code_cache.py):
    importing it (numba) took the recognizer half a second before it could declare its
    parameters and create its services, so their discovery began that much later.
    """
    from artplan_ros.code_cache import cached

    def compute() -> list[list]:
        return [[p.name, p.default, p.description, p.lo, p.hi] for p in _experience_params()]
    return [Param(*spec) for spec in cached('recognizer-params', compute)]


def _experience_params() -> list[Param]:
    """experience_params() from the ART constructor's signature (imports core/art.py)."""
    from artplan_ros.core import art

    specs = [Param('knowledge_reading', 'careful',
                   "reading of eqs. 15-16 for k: 'careful' or 'printed' (see core/knowledge.py)")]
    sig = inspect.signature(art.ShadowedART.__init__)
    for name, prm in sig.parameters.items():
        if name == 'self' or prm.kind in (prm.VAR_KEYWORD, prm.VAR_POSITIONAL):
            continue
        if not isinstance(prm.default, (bool, int, float, str)):
            continue
        lo, hi, desc = ART_RANGES.get(name, (None, None, f'ShadowedART {name}'))
        if isinstance(prm.default, float) and lo is None:
            lo, hi = -1e9, 1e9
        specs.append(Param(name, art.RECOGNIZER_DEFAULTS.get(name, prm.default), desc, lo, hi))
    return specs


#: seconds after a classify answer when its recognition is published (_publish_recognitions)
PUBLISH_DELAY = 0.0005
#: seconds after the start when an empty network's kernels load though no classify came
WARM_UP_AFTER = 1.0
#: seconds a stop waits for the kernels' load from numba's cache (0.4-0.7 s here)
WARM_LOAD_JOIN = 3.0


def _hold_numpy(experience, hold: bool) -> None:
    """
    Answer with the shadowed ART's numpy backend while the kernels load (`hold`), else 'auto'.

    Same labels and weights (core/art_numpy.py): a classify beside the warm-up answers at
    once instead of waiting for numba (0.4-0.7 s from its cache here, a cold compile 20 s).
    """
    from artplan_ros.core.art import ShadowedART     # imported by then (the experience's)
    net = experience.art
    if isinstance(net, ShadowedART):
        net.backend = 'numpy' if hold else 'auto'


#: the recognizer's own parameters, besides the Experience/ShadowedART ones
RECOGNIZER_EXTRA_PARAMS = [
    Param('knowledge_file', '', 'knowledge file: loaded at start if it exists (with its '
          'journal), kept current after each commit; empty = keep the experience in memory only'),
    Param('max_view_side', MAX_GRID_SIDE, 'largest structure-view side accepted', 1, 4096),
    Param('knowledge_fallback', '', 'where the experience is saved when knowledge_file cannot be '
          'written (disk full, read-only); empty = nowhere'),
    RUN_ID_PARAM,
]


class RecognizerNode(ArtNode):
    """Holds one Experience; classify / commit_episode services, recognition topic."""

    def __init__(self, stop, **kw) -> None:
        try:
            self.EXP_PARAMS = experience_params()
        except Exception as exc:  # noqa: BLE001 - the core must be importable to start
            raise StartupError(f'cannot import the ART network (core/art.py): {exc}') from None
        self.PARAMS = self.EXP_PARAMS + RECOGNIZER_EXTRA_PARAMS
        super().__init__('recognizer', stop, **kw)
        # the entities first, so their discovery overlaps the network's import and loading;
        # requests wait in DDS until the node spins, when the experience is there
        self._classify_cache: dict[tuple, tuple] = {}
        self._plan_msgs: dict = {}      # core ActionPlan -> its message (_plan_msg)
        self.rec_pub = self.create_publisher(RecognitionMsg, 'recognition', QOS_REPORT)
        self._recognitions: list = []   # of classify answers sent, to publish (_publish_...)
        # a one-shot timer, re-armed per answer (the EventsExecutor serves no guard conditions)
        self._publish_timer = self.create_timer(PUBLISH_DELAY, self._publish_recognitions,
                                                autostart=False)
        self.create_service(Classify, 'classify', self.on_classify)
        self.create_service(CommitEpisode, 'commit_episode', self.on_commit)
        self.create_service(Resume, 'resume', self.on_resume)
        self.create_service(SwitchKnowledge, 'switch_knowledge', self.on_switch)
        try:
            from artplan_ros.core.experience import Experience
        except Exception as exc:  # noqa: BLE001 - the core must be importable to start
            raise StartupError(f'cannot import the ART network (core/art.py): {exc}') from None

        kwargs = {p.name: self.p[p.name] for p in self.EXP_PARAMS}
        self.knowledge_path = self.p['knowledge_file']
        self.fallback = self.p['knowledge_fallback']
        self.throttled = ThrottledLog(self.get_logger())
        self.guard = RunGuard(self, self.p['run_id'], self.throttled)
        # why the last save failed (None: the file is current)
        self.unsaved: str | None = None
        self.lock = None
        self.store = None                # the knowledge file and its journal (core/journal.py)
        self._switched = ('', '', False)    # (knowledge_file, knowledge_from, loaded): last
        if self.knowledge_path:
            from artplan_ros.core.persistence import KnowledgeInUse, KnowledgeLock
            try:
                self.lock = KnowledgeLock(self.knowledge_path).acquire()
            except KnowledgeInUse as exc:
                raise StartupError(str(exc)) from None

        def factory():
            return Experience(**kwargs)
        try:
            if self.knowledge_path:
                self.store = self._store(self.knowledge_path)
                self.experience, loaded = self.store.load(factory)
            else:
                self.experience, loaded = factory(), False
        except (ValueError, TypeError) as exc:   # KnowledgeFileError is a ValueError
            raise StartupError(f'cannot start the recognizer: {exc}') from None
        if loaded:
            self.get_logger().info(f'loaded knowledge from {self.knowledge_path}: '
                                   f'{self.experience.n_classes} classes, '
                                   f'{len(self.experience.library)} plans, '
                                   f'{self.experience.episodes} episodes')
            self._warn_if_network_differs(kwargs)
        elif self.knowledge_path:
            self.get_logger().info(f'no knowledge in {self.knowledge_path} yet: 0 classes, '
                                   '0 plans, 0 episodes')
        self._factory = factory
        # in a thread: the node spins and answers while the kernels load, every request
        # meanwhile in the network's numpy backend (_hold_numpy: the same results).
        # An empty network answers its first classify without them (ShadowedART learns a
        # first sample in numpy): then they load once that answer is out (or WARM_UP_AFTER
        # s after the start), not beside the other nodes' start, all on the same two cores.
        # A cold compile runs in a child process that a stop ends (stop_warm_up): waiting
        # for it would hold the stop for seconds, and exiting while LLVM compiles in a
        # thread of this process can crash it.
        self._answered = threading.Event()
        self._kernels_ready = threading.Event()
        if self.experience.n_classes > 0 or self.p['shadow_metric'] == 'euclidean':
            self._answered.set()             # its first classify needs the kernels: now
        self._warm_lock = threading.Lock()
        self._stopping = self._loading = False
        self._compiler = None                # the child compiling the kernels (stop_warm_up)
        self._warm_thread = threading.Thread(target=self._warm_up, args=(kwargs,),
                                             name='warm-up', daemon=True)
        self._warm_thread.start()

    def _warn_if_network_differs(self, given: dict) -> None:
        """Log where a loaded network's parameters (which it keeps) differ from the node's."""
        saved = getattr(self.experience.art, 'params', {})
        diff = [f'{k} {saved[k]!r} (parameter: {v!r})' for k, v in given.items()
                if k in saved and saved[k] != v]
        if diff:
            self.get_logger().warning(
                f'the network in {self.knowledge_path} keeps the values it learned with: '
                + ', '.join(diff) + '; start without the file (or with another one) to use the '
                                    'parameters')

    def _warm_up(self, kwargs: dict) -> None:
        """
        Load the ART kernels (numba's cache; a cold cache compiled in a child process first).

        So a classify answers in milliseconds, not seconds. With an empty network they
        load once the first classify is answered (it needs none) or WARM_UP_AFTER s
        after the start, whichever comes first. A stop ends the child's compile
        (`stop_warm_up`): a process that exits while LLVM compiles in its thread can crash.
        """
        from artplan_ros.core import warm_kernels

        self._answered.wait(WARM_UP_AFTER)
        _hold_numpy(self.experience, True)
        mark('warm-up-start')
        try:
            if not warm_kernels.is_cached():
                with self._warm_lock:
                    if self._stopping:
                        return
                    self._compiler = warm_kernels.compile_apart(kwargs)
                err = self._compiler.communicate()[1]
                if self._stopping:
                    return
                if self._compiler.returncode != 0:
                    raise RuntimeError(f'the compile exited {self._compiler.returncode}: '
                                       + (err.strip().splitlines() or [''])[-1])
            with self._warm_lock:
                if self._stopping:
                    return
                self._loading = True
            warm_kernels.warm_up(kwargs)     # numba imported here too (core/jit.py)
        except Exception as exc:  # noqa: BLE001 - the first classify compiles then
            self.get_logger().warning(f'warming up the ART kernels failed: {exc}')
        self._kernels_ready.set()
        _hold_numpy(self.experience, False)
        mark('warm-up-done')

    def stop_warm_up(self) -> None:
        """End a compile in progress; wait for a load from numba's cache (under a second)."""
        with self._warm_lock:
            self._stopping = True
            compiler, loading = self._compiler, self._loading
        if compiler is not None and compiler.poll() is None:
            compiler.kill()
            compiler.wait()
        if loading:
            self._warm_thread.join(WARM_LOAD_JOIN)

    def on_classify(self, req: Classify.Request, resp: Classify.Response):
        refused = self.guard.refusal('classify', req)
        if refused:
            resp.ok, resp.error = False, refused
            return resp
        start, goal = (req.start_row, req.start_col), (req.goal_row, req.goal_col)
        key = (req.episode, bytes(memoryview(req.view.data).cast('B')) if req.view.data else b'',
               req.view.info.width, req.view.info.height, req.learn, req.phase, start, goal)
        ledger = self.experience.ledger
        if ledger.is_committed(req.run_id, req.robot, req.phase, req.episode):
            self._refuse('classify', req, resp, BadInput(
                f'episode {req.episode} of this run and phase is already committed '
                '(a restarted planner resumes after it: call resume)'))
            return resp
        if req.commit_first >= 0 and not ledger.is_committed(req.run_id, req.robot, req.phase,
                                                             req.commit_first):
            # the planner sent episode commit_first's commit before this request and relies on
            # the order (this recall reads the plan library that commit updates): arrived
            # before it, the request is refused and sent again once the commit is answered
            resp.ok = False
            resp.error = (f'{COMMIT_PENDING}: episode {req.commit_first} of this run and phase '
                          f'is not committed yet (asked before episode {req.episode})')
            self.get_logger().info(f"classify of robot '{req.robot}' episode {req.episode} "
                                   f'came before the commit of episode {req.commit_first}: '
                                   'refused, to be asked again')
            return resp
        cached = self._repeated(self._classify_cache, 'classify', req, key)
        if cached is not None:
            return cached
        try:
            view = occupancy_to_grid(req.view, max_side=self.p['max_view_side'])
            rec, plan = self.experience.recall(view, learn=bool(req.learn))
            ticket = ledger.issue(req.run_id, req.robot, req.phase,
                                  req.episode, rec.class_id, start, goal)
            resp.ok = True
            resp.ticket = ticket.number
            resp.recognition = self.guard.stamp(recognition_to_msg(rec, req.episode))
            resp.has_plan = plan is not None
            if plan is not None:
                resp.plan = self._plan_msg(plan)
            resp.recognition.header.stamp = self.get_clock().now().to_msg()
            self._recognitions.append(resp.recognition)     # once this answer is out
            self._publish_timer.reset()
            self._classify_cache[(req.run_id, req.robot)] = (key, resp)
        except Exception as exc:  # noqa: BLE001 - the service must answer
            self._refuse('classify', req, resp, exc)
        return resp

    def _plan_msg(self, plan):
        """
        Return the ActionPlan message of a recalled plan, made once per plan.

        A class's stored plan is recalled at every encounter and changes only when a
        commit stores a better one (a new frozen ActionPlan, so another key): building
        its message (a Move message per move) took 0.1-0.15 ms of every classify answer.
        """
        msg = self._plan_msgs.get(plan)
        if msg is None:
            if len(self._plan_msgs) >= 256:
                self._plan_msgs.clear()
            msg = self._plan_msgs[plan] = self.guard.stamp(plan_to_msg(plan))
        return msg

    def _publish_recognitions(self) -> None:
        """Publish the recognitions of the classify answers sent since the last call."""
        self._publish_timer.cancel()
        self._answered.set()                 # an answer is out: the kernels may load now
        pending, self._recognitions = self._recognitions, []
        for msg in pending:
            self.rec_pub.publish(msg)

    def on_commit(self, req: CommitEpisode.Request, resp: CommitEpisode.Response):
        from artplan_ros.core.ledger import CommitRefused
        refused = self.guard.refusal('commit_episode', req)
        if refused:
            resp.ok, resp.error = False, refused
            return resp
        try:
            if req.class_id >= max(self.experience.n_classes, 0) or req.class_id < -1:
                raise BadInput(f'class id {req.class_id} is unknown (the network has '
                               f'{self.experience.n_classes} classes)')
            ledger = self.experience.ledger
            ids = (req.run_id, req.robot, req.phase, int(req.episode))
            try:
                status = ledger.check_commit(
                    *ids,
                    int(req.ticket),
                    int(req.class_id),
                    int(req.path_length),
                    bool(req.reached_goal),
                    req.rng_state,
                    req.result_json,
                )
            except CommitRefused as exc:
                raise BadInput(str(exc)) from None
            if status == 'duplicate':
                stored, k, n = ledger.answer(*ids)
                resp.ok, resp.duplicate, resp.stored, resp.knowledge_level, resp.n_classes = (
                    True,
                    True,
                    stored,
                    k,
                    n,
                )
                self.get_logger().info(f"duplicate commit of robot '{req.robot}' episode "
                                       f'{req.episode} '
                                       '(already committed): sent the first answer, nothing '
                                       'counted again')
                return resp
            plan = msg_to_plan(req.plan) if req.has_plan else None
            stored, k, n = self.experience.commit(int(req.class_id), plan, int(req.path_length),
                                                  bool(req.reached_goal), bool(req.plan_failed))
            ledger.record(*ids, int(req.ticket), req.rng_state,
                          req.result_json, bool(stored), float(k), int(n))
            resp.ok, resp.stored, resp.knowledge_level, resp.n_classes = True, bool(
                stored), float(k), int(n)
            if self.knowledge_path and not self._save():
                resp.error = f'knowledge not saved: {self.unsaved}'
        except Exception as exc:  # noqa: BLE001 - the service must answer
            self._refuse('commit_episode', req, resp, exc)
        return resp

    def on_resume(self, req: Resume.Request, resp: Resume.Response):
        refused = self.guard.refusal('resume', req)
        if refused:
            resp.ok, resp.error = False, refused
            return resp
        committed, rng_state, results = self.experience.ledger.resume(
            req.run_id, req.robot, req.phase)
        resp.ok, resp.committed, resp.rng_state, resp.results = True, committed, rng_state, results
        if committed:
            self.get_logger().info(f"resume of robot '{req.robot}' phase '{req.phase}': "
                                   f'{len(committed)} '
                                   f'episodes committed, the last {committed[-1]}')
        return resp

    def on_switch(self, req: SwitchKnowledge.Request, resp: SwitchKnowledge.Response):
        """
        Work on another knowledge file from now on (the next phase of a graph run).

        The experience held now is current in its file and journal after every
        commit (a failed save is tried again first, and while it fails the switch
        is refused). The new file is locked, then loaded as it is when it exists,
        else started from `knowledge_from` (or fresh) and written at once; then
        the old file is written whole (its journal's records in it). Any refusal
        names the file and the problem and leaves everything as it was.
        """
        refused = self.guard.refusal('switch_knowledge', req)
        if refused:
            resp.ok, resp.error = False, refused
            return resp
        try:
            loaded = self._switch(str(req.knowledge_file), str(req.knowledge_from))
        except BadInput as exc:
            self.get_logger().error(f'rejected switch_knowledge: {exc}')
            resp.ok, resp.error = False, str(exc)
            return resp
        except Exception as exc:  # noqa: BLE001 - the service must answer
            self.get_logger().error(f'switch_knowledge failed: {type(exc).__name__}: {exc}')
            resp.ok, resp.error = False, f'{type(exc).__name__}: {exc}'
            return resp
        exp = self.experience
        resp.ok, resp.loaded = True, loaded
        resp.n_classes, resp.n_plans, resp.episodes = (
            int(exp.n_classes), len(exp.library), int(exp.episodes))
        return resp

    def _switch(self, path: str, source: str) -> bool:
        """Switch to `path` (see on_switch); True if it existed and was loaded; BadInput: no."""
        from artplan_ros.core.persistence import (KnowledgeFileError, KnowledgeInUse,
                                                  KnowledgeLock, load_knowledge)

        if (path and not Path(path).is_absolute()) or (source and not Path(source).is_absolute()):
            raise BadInput('knowledge_file and knowledge_from must be absolute paths '
                           f'(got {path!r}, {source!r})')
        if path and self.knowledge_path and Path(path) == Path(self.knowledge_path):
            # already on it: nothing to do. The very request that brought it here (a retry
            # after a lost answer, see Fast DDS's 'client will not receive response') gets
            # that switch's answer again
            return self._switched[2] if self._switched[:2] == (path, source) else True
        if not self.knowledge_path and self.experience.episodes > 0:
            raise BadInput(f'the experience held now ({self.experience.episodes} episodes) is '
                           'in memory only and would be lost; the switch is refused')
        if self.knowledge_path and self.unsaved is not None and not self._save(full=True):
            raise BadInput(f'the experience held now is not saved ({self.unsaved}); it stays '
                           'loaded and the switch is refused')
        if path and not Path(path).parent.is_dir():
            raise BadInput(f"{path}: the knowledge file's directory does not exist")
        if source and not path:
            raise BadInput('knowledge_from needs a knowledge_file to write the copy to')
        lock = None
        try:
            if path:
                try:
                    lock = KnowledgeLock(path).acquire()
                except KnowledgeInUse as exc:
                    raise BadInput(str(exc)) from None
            loaded = bool(path) and Path(path).exists()
            store = self._store(path) if path else None
            try:
                if loaded:
                    new, _ = store.load(self._factory)
                elif source:
                    if not Path(source).is_file():
                        raise BadInput(f'knowledge_from {source}: no such file')
                    new = load_knowledge(source, warn=self.get_logger().warning)
                else:
                    new = self._factory()
                if path and not loaded:
                    store.save(new)               # the phase's file exists from its start on
            except KnowledgeFileError as exc:
                raise BadInput(str(exc)) from None
        except BaseException:
            if lock is not None:
                lock.release()
            raise
        if self.store is not None:
            self._compact()                 # the phase's file whole, without its journal
            self.store.close()
        if self.lock is not None:
            self.lock.release()
        _hold_numpy(new, not self._kernels_ready.is_set())
        self.lock, self.knowledge_path, self.experience = lock, path, new
        self.store = store
        self.unsaved = None
        self._switched = (path, source, loaded)
        self._classify_cache.clear()
        what = (f'loaded {path}' if loaded else
                f"started {path or 'an in-memory experience'} from {source or 'nothing (fresh)'}")
        self.get_logger().info(f'switched knowledge: {what}: {new.n_classes} classes, '
                               f'{len(new.library)} plans, {new.episodes} episodes')
        if loaded or source:
            self._warn_if_network_differs({p.name: self.p[p.name] for p in self.EXP_PARAMS})
        return loaded

    def _compact(self) -> None:
        """Write the whole file when its journal has records; a failure leaves the journal."""
        from artplan_ros.core.persistence import KnowledgeFileError
        if self.unsaved is not None or not self.store.pending:
            return
        try:
            self.store.save(self.experience)
        except KnowledgeFileError as exc:
            self.get_logger().warning(f'{exc}: the journal {self.store.jpath} keeps the '
                                      'commits since the last full save')

    def _store(self, path: str):
        """Return the writer of the knowledge file `path`: a journal record per commit."""
        from artplan_ros.core.journal import KnowledgeStore
        return KnowledgeStore(path, warn=self.get_logger().warning)

    def _save(self, full: bool = False) -> bool:
        """
        Make the knowledge file hold the experience, else keep it in the fallback; True if saved.

        A commit appends a journal record (full: the whole file is written and the
        journal removed); either is on disk before the commit is answered. When it
        fails, the whole file is tried, then the fallback, and the reason logged.
        """
        from artplan_ros.core.persistence import KnowledgeFileError, save_with_fallback
        store = self.store
        try:
            if full or self.unsaved is not None:
                store.save(self.experience)
            else:
                store.commit(self.experience)
            why = None
        except KnowledgeFileError:
            why = save_with_fallback(self.knowledge_path, self.experience, self.fallback,
                                     save=lambda: store.save(self.experience))
        if why is None:
            if self.unsaved is not None:
                self.get_logger().info(f'knowledge saved to {self.knowledge_path} again')
                if self.fallback:
                    Path(self.fallback).unlink(missing_ok=True)
            self.unsaved = None
            return True
        self.unsaved = why
        self.throttled.warning(f'save:{why}', f'knowledge not saved: {why}')
        return False

    def on_shutdown(self) -> None:
        """
        Write the whole knowledge file (journal records in it), then drop the lock.

        A failed save is tried once more (the disk may have room again); when the
        file is current through its journal, a failed full save only leaves the journal.
        """
        try:
            self._publish_recognitions()    # a stop right after an answer: still published
        except Exception as exc:  # noqa: BLE001 - the context may be gone (Ctrl-C)
            self.get_logger().warning(f'recognitions not published at shutdown: {exc}')
        if self.store is not None:
            if self.unsaved is not None:
                if not self._save(full=True):
                    self.get_logger().error(f'knowledge not saved: {self.unsaved}')
            else:
                self._compact()
            self.store.close()
        if self.lock is not None:
            self.lock.release()

    def _repeated(self, cache: dict, what: str, req, key: tuple):
        """Return the answer already sent to this robot for the same request (a retry), or None."""
        cached = cache.get((req.run_id, req.robot))
        if cached is None or cached[0] != key:
            return None
        self.get_logger().info(f"repeated {what} of robot '{req.robot}' episode {req.episode}: "
                               'sent the cached answer')
        return cached[1]

    def _refuse(self, service: str, req, resp, exc: Exception) -> None:
        """Answer ok=False with the reason: bad input named as such, anything else by its type."""
        if isinstance(exc, BadInput):
            self.get_logger().error(
                f"rejected {service} (robot '{req.robot}', episode {req.episode}): {exc}")
            resp.ok, resp.error = False, str(exc)
        else:
            self.get_logger().error(f'{service} failed: {type(exc).__name__}: {exc}')
            resp.ok, resp.error = False, f'{type(exc).__name__}: {exc}'


def main(args: list[str] | None = None) -> int:
    """`ros2 run artplan_ros recognizer`: exit 0 on Ctrl-C/SIGTERM, 2 (one line) on a bad start."""
    skip_idle_coverage()        # numba's import of coverage: 0.05 s of the start, for nothing
    stop = stop_on_signals()
    try:
        init_ros(args)
        node = RecognizerNode(stop)
    except StartupError as exc:
        return startup_failed('recognizer', exc)
    try:
        node.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.stop_warm_up()
        node.destroy_node()
        rclpy.try_shutdown()
        gc.freeze()          # exit without the collector's last passes (common.stop_on_signals)
    return node.exit_code


if __name__ == '__main__':
    sys.exit(main())
