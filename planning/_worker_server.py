"""The warm planning worker's server side: run by planning.worker as its own process.

    python -P planning/_worker_server.py DOWNWARD_DIR [DOMAIN ...]

Imports Fast Downward's translator (the `fast_downward.translate` package)
once, parses the DOMAIN files given (so that the first request, often an
abort in the first ticks, does not parse its domain), then serves one
request per line of stdin (JSON) with one JSON line on its protocol pipe.
Per request it writes `output.sas` with planning/sas_writer.py when the
client asks for it and that module knows the problem (the kitchen domain: a
few ms where the translator takes tens; the translator's own variable order
is applied to it). Otherwise it forks: the child runs the translator from
the state right after import (the translator keeps module globals, so a
fresh fork per request is what makes two requests in a row independent and
identical to the driver's fresh translator process), writes `output.sas`,
and exits with the translator's exit code. Then the `downward` search binary
runs with that file on stdin, as the driver runs it. Deadlines and `improve_s`
are enforced here (SIGKILL), and so is a cancel: the line `{"cancel": true}`
arriving while a request is served stops it at once (its answer says
`"stopped": "cancelled"`; a cancel that arrives after its request is ignored).
The client kills this whole process group if it ever overruns.

Only the standard library and the translator are imported: this file must not
import the project's `planning` package, nor may the project import the
translator (its own `pddl` package would be shadowed).
"""

from __future__ import annotations

import contextlib
import gc
import importlib.util
import json
import math
import os
import re
import resource
import select
import signal
import sys
import time
import traceback

_POLL_S = 0.002
TRANSLATE_CRITICAL_ERROR = 30
TRANSLATE_OUT_OF_MEMORY = 20
TRANSLATE_INPUT_ERROR = 31


class _Requests:
    """Request lines from stdin, read unbuffered so that `_wait` can see a cancel
    line arrive (select on the fd) while a request is being served."""

    def __init__(self, fd: int = 0) -> None:
        self.fd = fd
        self._buf = b""

    def _fill(self) -> bool:
        chunk = os.read(self.fd, 1 << 16)
        self._buf += chunk
        return bool(chunk)

    def next(self) -> str | None:
        """The next request line that is not a cancel (a cancel that came after its
        request ended is stale), or None at EOF."""
        while True:
            while b"\n" not in self._buf:
                if not self._fill():
                    return None
            line, _, self._buf = self._buf.partition(b"\n")
            text = line.decode()
            if text.strip() and not _is_cancel(text):
                return text

    def cancelled(self) -> bool:
        """Whether a cancel line has arrived (read without blocking; other lines stay)."""
        while select.select([self.fd], [], [], 0)[0]:
            if not self._fill():
                return True  # EOF: the client is gone, stop what it asked for
        lines = self._buf.split(b"\n")
        rest, found = [], False
        for line in lines[:-1]:
            if _is_cancel(line.decode()):
                found = True
            else:
                rest.append(line)
        self._buf = b"".join(x + b"\n" for x in rest) + lines[-1]
        return found


def _is_cancel(line: str) -> bool:
    return line.strip() == CANCEL


CANCEL = '{"cancel": true}'  # the line planning.worker sends to stop the request in hand


def _load(downward_dir: str):
    # The driver's aliases: only in this process, never in the client's.
    sys.path.insert(0, downward_dir)
    import fast_downward.translate.main  # noqa: F401  (the warm import)
    from driver import aliases  # type: ignore[import-not-found]
    from fast_downward.translate import options as fd_options
    from fast_downward.translate import pddl_parser  # noqa: F401

    del sys.path[0]
    global _ARG_PARSER, _WRITER
    _ARG_PARSER = fd_options.get_arg_parser()  # building it costs ~5 ms a request
    from fast_downward.translate import sas_tasks, variable_order  # noqa: F401
    # planning/sas_writer.py, by path: importing the project's planning package
    # here is what the module docstring forbids
    spec = importlib.util.spec_from_file_location(
        "kitchen_sas_writer", os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                           "sas_writer.py"))
    _WRITER = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = _WRITER  # (its dataclass looks its module up)
    spec.loader.exec_module(_WRITER)
    return aliases


_WRITER = None


class _Interrupted(Exception):
    """The deadline passed, or a cancel came, while this process wrote a task."""


@contextlib.contextmanager
def _interrupted_at(deadline: float, requests: _Requests | None):
    """Raise _Interrupted in the block once `deadline` passes or a cancel line
    arrives (looked at every 10 ms): the SAS writer runs in this process, not in
    a child that `_wait` could kill. (A big unbatched kitchen takes it a second.)"""
    def check(_sig, _frame):
        if time.perf_counter() >= deadline:
            raise _Interrupted("deadline")
        if requests is not None and requests.cancelled():
            raise _Interrupted("cancelled")

    previous = signal.signal(signal.SIGALRM, check)
    signal.setitimer(signal.ITIMER_REAL, 0.01, 0.01)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


_DOMAIN_TEXTS: dict[tuple[str, int, int], str] = {}


def _domain_text(path: str) -> str:
    """The domain file's text, read once per file version (each batch names it)."""
    st = os.stat(path)
    key = (path, st.st_mtime_ns, st.st_size)
    if key not in _DOMAIN_TEXTS:
        if len(_DOMAIN_TEXTS) > 8:
            _DOMAIN_TEXTS.clear()
        with open(path) as f:
            _DOMAIN_TEXTS[key] = f.read()
    return _DOMAIN_TEXTS[key]


def _direct_sas(domain: str, problem: str, sas: str) -> str | None:
    """Write `sas` with planning/sas_writer.py, its variables in the translator's
    order (variable_order: the causal graph's; the search's tie-breaking
    follows it, and plans cost 4% more without it on a 400-item kitchen's
    batches). None when written, else why not (the translator runs instead)."""
    from fast_downward.translate import sas_tasks, variable_order

    domain_text = _domain_text(domain)
    with open(problem) as f:
        problem_text = f.read()
    try:
        parts = _WRITER.sas_parts(domain_text, problem_text)
    except _WRITER.Declined as why:
        return str(why)
    task = sas_tasks.SASTask(
        sas_tasks.SASVariables(parts.ranges, parts.layers, parts.value_names),
        [sas_tasks.SASMutexGroup(facts) for facts in parts.mutexes],
        sas_tasks.SASInit(parts.init), sas_tasks.SASGoal(parts.goal),
        [sas_tasks.SASOperator(f"({name})", prevail, pre_post, cost)  # (its output strips them)
         for name, prevail, pre_post, cost in parts.operators],
        [sas_tasks.SASAxiom(condition, effect) for condition, effect in parts.axioms],
        True)
    with open(os.devnull, "w") as quiet, contextlib.redirect_stdout(quiet):
        variable_order.find_and_apply_variable_order(task, True, True)
    with open(sas, "w") as f:
        task.output(f)
    return None


_ARG_PARSER = None
_PROTO_FD: int | None = None  # the protocol pipe (the original stdout)


def _search_options(aliases, alias: str | None, search: list[str] | None) -> list[str] | None:
    if search is not None:
        return list(search)
    name = alias or "lama-first"
    if name not in aliases.ALIASES:
        return None  # a portfolio: the client falls back to the driver
    return [x.replace(" ", "").replace("\n", "") for x in aliases.ALIASES[name]]


_DOMAINS: dict[tuple[str, int, int], tuple] = {}


def _parsed_domain(path: str) -> tuple | None:
    """The domain as the translator's parser makes it, parsed once per file version
    (in this process; each fork gets a copy-on-write copy to normalize). None
    when it does not parse: the fork then parses it and reports the error."""
    from fast_downward.translate.pddl_parser import parsing_functions
    from fast_downward.translate.pddl_parser.pddl_file import parse_pddl_file

    try:
        st = os.stat(path)
    except OSError:
        return None
    key = (path, st.st_mtime_ns, st.st_size)
    if key not in _DOMAINS:
        try:
            with open(os.devnull, "w") as quiet, contextlib.redirect_stdout(quiet):
                domain_pddl = parse_pddl_file("domain", path)  # (parser warnings: dropped)
                if not isinstance(domain_pddl, list):
                    return None
                parsed = tuple(parsing_functions.parse_domain_pddl(
                    parsing_functions.Context(), domain_pddl))
        except BaseException:
            return None
        if len(_DOMAINS) > 8:
            _DOMAINS.clear()
        _DOMAINS[key] = parsed
        gc.collect()
        gc.freeze()  # the forks share these pages instead of copying them on a gc pass
    return _DOMAINS[key]


def _use_parsed_domain(parsed: tuple) -> None:
    """In the fork: make `pddl_parser.open` reuse the parsed domain; the rest is
    `parsing_functions.parse_task` unchanged."""
    from fast_downward.translate import pddl, pddl_parser
    from fast_downward.translate.pddl_parser import parsing_functions as pf
    from fast_downward.translate.pddl_parser.pddl_file import parse_pddl_file

    def open_task(domain_filename=None, problem_filename=None):
        context = pf.Context()
        domain_name, domain_requirements, types, type_dict, constants, predicates, \
            predicate_dict, functions, actions, axioms = parsed
        problem_pddl = parse_pddl_file("problem", problem_filename)
        if not isinstance(problem_pddl, list):
            context.error("Invalid definition of a PDDL problem.")
        problem_name, problem_domain_name, problem_requirements, objects, init, goal, \
            use_metric = pf.parse_problem_pddl(context, problem_pddl, type_dict,
                                               predicate_dict, {c.name for c in constants})
        if domain_name != problem_domain_name:
            context.error(f"The domain name specified by the problem file "
                          f"({problem_domain_name}) does not match the name specified "
                          f"by the domain file ({domain_name}).")
        requirements = pddl.Requirements(sorted(set(
            domain_requirements.requirements + problem_requirements.requirements)))
        objects = constants + objects
        pf.check_for_duplicates(context, [o.name for o in objects], "object")
        pf.check_for_duplicates(context, [a.name for a in actions], "action")
        init += [pddl.Atom("=", (obj.name, obj.name)) for obj in objects]
        return pddl.Task(
            domain_name, problem_name, requirements, types, objects,
            predicates, functions, init, goal, actions, axioms, use_metric)

    pddl_parser.open = open_task


def _translate_child(domain: str, problem: str, sas: str, options: list[str], log_fd: int,
                     cpu_s: int, parsed: tuple | None) -> None:
    """In the forked child: translate and _exit with the translator's code."""
    code = TRANSLATE_CRITICAL_ERROR
    # The translator allocates millions of small objects and frees them at exit:
    # collecting cycles on the way costs 30-40% of its time (measured: 400 items
    # 1.7 s -> 1.1 s, same peak memory) and, in a fork, copies the parent's pages.
    gc.disable()
    try:
        # Not the server's pipes: a child holding them kept a client whose server had
        # died waiting for the end of the pipe until the child was done (a killed
        # server's 10 s translation, measured).
        if _PROTO_FD is not None:
            os.close(_PROTO_FD)
        os.close(0)
        if parsed is not None:
            _use_parsed_domain(parsed)
        os.dup2(log_fd, 1)
        os.dup2(log_fd, 2)
        os.close(log_fd)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        resource.setrlimit(resource.RLIMIT_CPU, (cpu_s, cpu_s + 1))
        from fast_downward.translate import options as fd_options
        from fast_downward.translate import pddl_parser
        from fast_downward.translate.main import main

        args = [domain, problem, *options, "--sas-file", sas]
        if _ARG_PARSER is not None:
            fd_options.options = _ARG_PARSER.parse_args(args)
        else:
            fd_options.set_options(args)
        try:
            main()
            code = 0
        except MemoryError:  # (no reserve is kept: writing one costs ~4 ms a request)
            print("Translator ran out of memory")
            code = TRANSLATE_OUT_OF_MEMORY
        except pddl_parser.ParseError as err:
            print(err)
            code = TRANSLATE_INPUT_ERROR
        except SystemExit as err:
            code = err.code if isinstance(err.code, int) else 1
            if code == 1:
                code = TRANSLATE_CRITICAL_ERROR
        except BaseException:
            traceback.print_exc(file=sys.stdout)
            code = TRANSLATE_CRITICAL_ERROR
    finally:
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(code)


def _exit_code(status: int) -> int:
    if os.WIFEXITED(status):
        return os.WEXITSTATUS(status)
    return -os.WTERMSIG(status)


def _plan_files(workdir: str) -> list[str]:
    single = os.path.join(workdir, "sas_plan")
    if os.path.exists(single):
        return [single]
    numbered = []
    for name in os.listdir(workdir):
        stem, _, suffix = name.rpartition(".")
        if stem == "sas_plan" and suffix.isdigit():
            numbered.append((int(suffix), os.path.join(workdir, name)))
    return [p for _, p in sorted(numbered)]


def _pidfd(pid: int) -> int | None:
    try:
        return os.pidfd_open(pid)
    except (AttributeError, OSError):  # no pidfd (old kernel): poll instead
        return None


def _first_plan_complete(workdir: str) -> bool:
    """Whether the search has finished writing a plan: the file exists and ends
    with its cost line. (Seen half-written, a plan killed at `improve_s=0` the
    moment its file appeared was unreadable: a TIMEOUT after 50 ms.)"""
    files = _plan_files(workdir)
    if not files:
        return False
    try:
        with open(files[0], "rb") as f:
            return b"; cost =" in f.read()
    except OSError:
        return False


def _plan_cost(path: str) -> int | None:
    try:
        with open(path, "rb") as f:
            found = re.search(rb"; cost = (\d+)", f.read())
    except OSError:
        return None
    return int(found.group(1)) if found else None


def _wait(pid: int, deadline: float, workdir: str | None, improve_s: float | None,
          first_seen: list[float], bound: int | None = None,
          requests: _Requests | None = None,
          first_plan_by: float | None = None) -> tuple[int | None, str | None, int]:
    """Wait for `pid`; SIGKILL it at the deadline, `improve_s` after the first plan,
    once a plan costs no more than `bound` (a lower bound: no better plan exists),
    at `first_plan_by` with no plan yet ("first_plan_s"), or when the client sends
    a cancel line on `requests` ("cancelled").
    Returns (exit code or None when killed, why it was killed, its max RSS in kB).

    Wakes the moment the child exits (a pidfd), not at the next poll: on a small
    problem the translator and the search take tens of milliseconds each, and a
    poll interval is paid twice per request. Plan files are still polled for."""
    fd = _pidfd(pid)
    judged = 0  # plan files whose cost was read
    cancel_ready = True  # (the first pass looks too: a cancel may already be waiting)
    try:
        while True:
            done, status, usage = os.wait4(pid, os.WNOHANG)
            now = time.perf_counter()
            if workdir is not None and not first_seen and _first_plan_complete(workdir):
                first_seen.append(now)
            if done:
                return _exit_code(status), None, usage.ru_maxrss
            why = None
            if bound is not None and first_seen and workdir is not None:
                files = _plan_files(workdir)
                if len(files) > judged:
                    cost = _plan_cost(files[-1])
                    if cost is not None:  # (complete: its cost line is written last)
                        judged = len(files)
                        if cost <= bound:
                            why = "bound"
            if why is not None:
                pass
            elif requests is not None and cancel_ready and requests.cancelled():
                why = "cancelled"
            elif now >= deadline:
                why = "deadline"
            elif first_plan_by is not None and not first_seen and now >= first_plan_by:
                why = "first_plan_s"
            elif improve_s is not None and first_seen and now >= first_seen[0] + improve_s:
                why = "improve_s"
            if why is not None:
                os.kill(pid, signal.SIGKILL)
                _, _, usage = os.wait4(pid, 0)
                return None, why, usage.ru_maxrss
            watching = workdir is not None and (not first_seen or improve_s is not None
                                                 or bound is not None)
            timeout = deadline - now
            if first_plan_by is not None and not first_seen:
                timeout = min(timeout, first_plan_by - now)
            if watching:
                timeout = min(timeout, _POLL_S)
            if improve_s is not None and first_seen:
                timeout = min(timeout, first_seen[0] + improve_s - now)
            watch = [] if requests is None else [requests.fd]
            if fd is None:  # (no pidfd: poll)
                ready = select.select(watch, [], [], min(max(timeout, 0.0), _POLL_S))[0]
                cancel_ready = bool(ready)
            else:
                ready = select.select([fd, *watch], [], [], max(timeout, 0.0))[0]
                cancel_ready = bool(watch) and watch[0] in ready
    finally:
        if fd is not None:
            os.close(fd)


def _serve_one(req: dict, aliases, search_bin: str, requests: _Requests | None = None) -> dict:
    start = time.perf_counter()
    timeout_s = float(req["timeout_s"])
    deadline = start + timeout_s
    workdir = req["workdir"]
    search = _search_options(aliases, req.get("alias"), req.get("search"))
    if search is None:
        return {"fallback": True}
    cpu_s = math.ceil(timeout_s) + 1
    log_path = os.path.join(workdir, "planner.log")
    sas = os.path.join(workdir, "output.sas")
    plan_file = os.path.join(workdir, "sas_plan")
    out: dict = {"fallback": False, "translate_rss_kb": 0, "search_rss_kb": 0}
    with open(log_path, "ab", buffering=0) as log:
        declined = "not asked for"
        if req.get("sas_writer") and not req.get("translate_options"):
            try:
                with _interrupted_at(deadline, requests):
                    declined = _direct_sas(req["domain"], req["problem"], sas)
            except _Interrupted as why:
                log.write(f"INFO     SAS writer stopped: {why}\n".encode())
                out.update(exit_code=None, stopped=str(why), plans=[], first_plan_ms=None,
                           translate_ms=(time.perf_counter() - start) * 1000,
                           translator="sas_writer")
                return out
            except Exception:  # a bug there: the translator still plans
                declined = "failed:\n" + traceback.format_exc()
        if declined is None:
            log.write(b"INFO     SAS written by planning/sas_writer.py (warm worker).\n")
            code, stopped = 0, None
            out["translate_rss_kb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
            out["translator"] = "sas_writer"
        else:
            parsed = _parsed_domain(req["domain"]) if req.get("cache_domain", True) else None
            log.write(f"INFO     SAS writer: {declined}\n".encode())
            log.write(b"INFO     Running translator (warm worker).\n")
            pid = os.fork()
            if pid == 0:  # the child
                _translate_child(req["domain"], req["problem"], sas,
                                 list(req.get("translate_options") or ()), log.fileno(), cpu_s,
                                 parsed)
            code, stopped, rss = _wait(pid, deadline, None, None, [], requests=requests)
            out["translate_rss_kb"] = rss
            out["translator"] = "translator"
        out["translate_ms"] = (time.perf_counter() - start) * 1000
        log.write(f"INFO     translate exit code: {code}\n".encode())
        if stopped is not None or code != 0:
            out.update(exit_code=code, stopped=stopped, plans=[], first_plan_ms=None)
            return out
        log.write(b"INFO     Running search (release).\n")
        args = [search_bin, *search, "--internal-plan-file", plan_file]
        actions = [
            (os.POSIX_SPAWN_OPEN, 0, sas, os.O_RDONLY, 0),
            (os.POSIX_SPAWN_DUP2, log.fileno(), 1),
            (os.POSIX_SPAWN_DUP2, log.fileno(), 2),
        ]
        search_start = time.perf_counter()
        spid = os.posix_spawn(search_bin, args, os.environ, file_actions=actions,
                              setsigdef=(signal.SIGTERM, signal.SIGINT, signal.SIGPIPE))
        first_seen: list[float] = []
        first_plan_s = req.get("first_plan_s")
        code, stopped, rss = _wait(spid, deadline, workdir, req.get("improve_s"), first_seen,
                                   req.get("bound"), requests,
                                   None if first_plan_s is None else search_start + first_plan_s)
        out["search_rss_kb"] = rss
        out["search_ms"] = (time.perf_counter() - search_start) * 1000
        log.write(f"INFO     search exit code: {code}\n".encode())
    plans = []
    files = _plan_files(workdir)
    if stopped == "improve_s" and req.get("improve_s") == 0:
        files = files[:1]  # the first plan, not whichever better one was also written
    for path in files:
        with open(path) as f:
            plans.append(f.read())
    out.update(
        exit_code=code, stopped=stopped, plans=plans,
        first_plan_ms=None if not first_seen else (first_seen[0] - start) * 1000,
    )
    return out


def main() -> int:
    downward_dir = sys.argv[1]
    search_bin = os.path.join(downward_dir, "builds", "release", "bin", "downward")
    # Our protocol channel is the original stdout; anything printed goes to stderr.
    global _PROTO_FD
    _PROTO_FD = os.dup(1)
    proto = os.fdopen(_PROTO_FD, "w", buffering=1)
    os.dup2(2, 1)
    aliases = _load(downward_dir)
    for domain in sys.argv[2:]:
        _parsed_domain(domain)
    gc.collect()
    gc.freeze()
    proto.write(json.dumps({"ready": True, "pid": os.getpid()}) + "\n")
    requests = _Requests(sys.stdin.fileno())
    while (line := requests.next()) is not None:
        try:
            resp = _serve_one(json.loads(line), aliases, search_bin, requests)
        except Exception:  # a bug here must not take the worker down silently
            resp = {"error": traceback.format_exc()}
        proto.write(json.dumps(resp) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
