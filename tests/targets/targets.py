#!/usr/bin/env python3
"""Onboard-target checks of holdfast (docs/targets.md).

For each target (host, Cortex-M7, Cortex-M4, armhf and aarch64 Linux): build and install the
package with the target's toolchain (cmake/toolchains/), build the test images against it as a
firmware project would (find_package(holdfast)), run them (QEMU for the ARM targets, with the
instruction-count plugin), compare their output with the host's, check the symbols, and report.

Subcommands (the ctest tests of tests/targets/CMakeLists.txt call them; scripts/targets runs
those tests and `report`):
  clean     empty the results folder and start a new run id (the fixture every other test needs)
  package   configure, build and install holdfast for a target
  image     configure and build tests/targets/firmware against an installed package
  run       run one image, compare with the host output, write <results>/<target>_<controller>.json
  symbols   no heap, exception or C++-runtime symbol in the controllers and images of a target
  float     float controller against double on the host, within the documented tolerance
  consumer  build and run examples/firmware_consumer against the installed host package
  count     any controller: build its image from its generated folder and the steps of one of its
            runs (holdfast-validate --target-vectors), run it, print flash, RAM, stack and the
            instructions per step against its sample time (docs/your-vehicle.md)
  report    the docs/targets.md tables from the results; --check fails on a missed target or a
            missing result, and exits with 77 (skipped) when a target was skipped or not run
  skip      print why a target is skipped and exit with 77 (ctest SKIP_RETURN_CODE)

Results carry the id of the run they belong to (<results>/run.json, written by `clean`, which
ctest runs first in every invocation): the report uses only the current run's results, so a file
left from an earlier build or run is never read as a pass.
"""
import argparse
import glob
import json
import os
import re
import shutil
import statistics
import struct
import subprocess
import sys
import time

# Compile flags of every build, host included. -ffp-contract=off: Cortex-M4/M7 and AArch64 have
# fused multiply-add and GCC contracts a*b + c by default, x86-64 (baseline) and armhf (VFPv3-D16)
# do not; without contraction the results are bit-identical (docs/targets.md).
FLAGS = "-O2 -DNDEBUG -ffp-contract=off"
# Analysis only (no effect on the code): per-function stack frames and the call graph.
ANALYSIS_FLAGS = "-fstack-usage -fcallgraph-info=su"
CMAKE = os.environ.get("HOLDFAST_CMAKE", "cmake")
JOBS = "2"  # never more than two compile jobs (shared machine)
SAMPLE_TIME = 0.2  # [s], the controllers' Ts: the time budget of one step
STACK_BUDGET = 8192  # [bytes]
FLOAT_TOLERANCE = 0.1  # [N], documented float-vs-double tolerance (max-norm of the thrust)
SKIP = 77


class Target:
    def __init__(self, name, title, toolchain, kind, prefix, qemu=None, board=None, clock_mhz=None,
                 cpi=None, budget_cpi=None, budget_fraction=None, budget_controllers=(), extra_flags="",
                 exact=True):
        self.name, self.title, self.toolchain, self.kind, self.prefix = name, title, toolchain, kind, prefix
        # exact: compared with the host bit for bit; else within the two certified bounds (SIMD builds)
        self.extra_flags, self.exact = extra_flags, exact
        self.qemu, self.board = qemu, board
        self.clock_mhz, self.cpi = clock_mhz, cpi  # cpi: (low, high) cycles per instruction
        self.budget_cpi, self.budget_fraction, self.budget_controllers = budget_cpi, budget_fraction, budget_controllers

    @property
    def bare_metal(self):
        return self.kind == "qemu-system"

    def tool(self, name):
        return self.prefix + name


TARGETS = {t.name: t for t in [
    # The reference: x86-64 with Eigen's SIMD kernels off, so that its arithmetic is that of the
    # Cortex-M and armhf builds (no SIMD unit Eigen uses there) operation for operation.
    Target("host", "host x86-64, scalar Eigen (reference)", None, "host", "", extra_flags="-DEIGEN_DONT_VECTORIZE"),
    Target("m7", "Cortex-M7, FPv5-D16 (mps2-an500)", "arm-none-eabi-cortex-m7.cmake", "qemu-system",
           "arm-none-eabi-", qemu="qemu-system-arm", board="mps2-an500", clock_mhz=480, cpi=(0.6, 1.0),
           budget_cpi=1.0, budget_fraction=0.1,
           budget_controllers=("koch2017", "koch2017_float", "koch2017_estimator")),
    Target("m4", "Cortex-M4F, FPv4-SP-D16 (mps2-an386)", "arm-none-eabi-cortex-m4.cmake", "qemu-system",
           "arm-none-eabi-", qemu="qemu-system-arm", board="mps2-an386", clock_mhz=168, cpi=(1.2, 1.8),
           budget_cpi=1.5, budget_fraction=1.0,
           budget_controllers=("koch2017_float", "koch2017_estimator_float")),
    Target("armhf", "armhf Linux, ARMv7-A VFPv3-D16 (qemu-arm)", "arm-linux-gnueabihf.cmake", "qemu-user",
           "arm-linux-gnueabihf-", qemu="qemu-arm"),
    # NEON on, as a real aarch64 build: Eigen's NEON kernels sum in another order and use fused
    # multiply-add intrinsics, so the results differ in the last bits.
    Target("aarch64", "aarch64 Linux, ARMv8-A + NEON (qemu-aarch64)", "aarch64-linux-gnu.cmake", "qemu-user",
           "aarch64-linux-gnu-", qemu="qemu-aarch64", exact=False),
]}

HEAP = re.compile(r"^(malloc|calloc|realloc|free|_malloc_r|_calloc_r|_realloc_r|_free_r|_sbrk|_sbrk_r|sbrk|"
                  r"aligned_alloc|posix_memalign|memalign|_Zn[wa]\w*|_Zd[la]\w*)$")
CXX_RUNTIME = re.compile(r"^(__cxa_\w+|_Unwind_\w+|__gxx_personality\w*|__aeabi_unwind_cpp_pr\d|"
                         r"_ZSt\d*__throw\w*|_ZTI\w+|_ZTS\w+|_ZTV\w+)$")
# (sqrt: libm's double square root, software on a single-precision FPU; sqrtf is an instruction)
SOFT_DOUBLE = re.compile(r"^(__aeabi_(d\w+|f2d|i2d|ui2d|l2d|ul2d)|sqrt)$")
SOFT_DOUBLE_ALLOWED = ("__aeabi_f2d",)


def log(*args):
    print(*args, flush=True)


def run(cmd, **kw):
    log("+ " + " ".join(cmd))
    return subprocess.run(cmd, check=True, **kw)


def run_id(results):
    """The id of the current run (<results>/run.json, from `clean`); started here if there is none."""
    path = os.path.join(results, "run.json")
    if not os.path.exists(path):
        write_run(results)
    with open(path) as f:
        return json.load(f)["run"]


def write_run(results):
    os.makedirs(results, exist_ok=True)
    with open(os.path.join(results, "run.json"), "w") as f:
        json.dump({"run": f"{time.time_ns()}-{os.getpid()}", "source": source_state()}, f, indent=1)


def write_result(results, name, data):
    """<results>/<name>.json, stamped with the current run id."""
    data = dict(data, run=run_id(results))
    with open(os.path.join(results, name + ".json"), "w") as f:
        json.dump(data, f, indent=1)


def remove_results(results, *names):
    """Removes earlier outputs before a step runs, so that a step that fails leaves none."""
    for name in names:
        for path in glob.glob(os.path.join(results, name)):
            os.remove(path)


def cmake_common(target, toolchain_dir):
    # Ninja builds several named targets in parallel (make's top level is .NOTPARALLEL).
    args = ["-G", "Ninja"] if shutil.which("ninja") else []
    flags = f"{FLAGS} {target.extra_flags} {ANALYSIS_FLAGS}".replace("  ", " ")
    args += ["-DCMAKE_BUILD_TYPE=Release", f"-DCMAKE_CXX_FLAGS_RELEASE={flags}", f"-DCMAKE_C_FLAGS_RELEASE={flags}"]
    if target.toolchain:
        args.append(f"--toolchain={os.path.join(toolchain_dir, target.toolchain)}")
    return args


# ---------------------------------------------------------------------------------------------
def cmd_package(a):
    t = TARGETS[a.target]
    # The target's first step: from here on the report expects all of its results.
    remove_results(a.results, f"{a.target}_*", f"symbols_{a.target}.json")
    write_result(a.results, f"started_{a.target}", {"target": a.target, "controllers": a.controllers.split(",")})
    run([CMAKE, "-S", a.source, "-B", a.build, *cmake_common(t, os.path.join(a.source, "cmake", "toolchains")),
         "-DHOLDFAST_BUILD_GENERATOR=OFF", "-DHOLDFAST_BUILD_TESTS=OFF", "-DHOLDFAST_BUILD_EXAMPLES=OFF",
         "-DHOLDFAST_BUILD_BENCHMARKS=OFF", f"-DCMAKE_INSTALL_PREFIX={a.prefix}"], stdout=subprocess.DEVNULL)
    build = [CMAKE, "--build", a.build, "-j", JOBS]
    if not a.all:
        build += ["--target"] + [f"holdfast_generated_{c}" for c in a.controllers.split(",")]
    run(build)
    shutil.rmtree(a.prefix, ignore_errors=True)
    if a.all:
        run([CMAKE, "--install", a.build], stdout=subprocess.DEVNULL)
    else:
        for component in ["holdfast_runtime"] + a.controllers.split(","):
            run([CMAKE, "--install", a.build, "--component", component], stdout=subprocess.DEVNULL)
    log(f"package {a.target}: installed in {a.prefix}")


def cmd_image(a):
    t = TARGETS[a.target]
    scenario = [c for c in (a.scenario_controllers or "").split(",") if c]
    for c in scenario:  # the main build writes them (tests/targets/CMakeLists.txt, holdfast-validate --target-vectors)
        vectors = os.path.join(a.scenario_vectors or "", c, "holdfast_scenario_vectors.hpp")
        if not os.path.exists(vectors):
            raise SystemExit(f"FAIL image {a.target}: no scenario vectors for {c} ({vectors}). Fix: build the main build's "
                             f"target holdfast_target_scenario_vectors")
    run([CMAKE, "-S", a.source, "-B", a.build, *cmake_common(t, a.toolchains), f"-DCMAKE_PREFIX_PATH={a.prefix}",
         f"-DHOLDFAST_TARGET={a.target}", f"-DHOLDFAST_TARGET_CONTROLLERS={a.controllers.replace(',', ';')}",
         f"-DHOLDFAST_TARGET_VECTORS_DIR={a.vectors}",
         f"-DHOLDFAST_TARGET_SCENARIO_CONTROLLERS={';'.join(scenario)}",
         f"-DHOLDFAST_TARGET_SCENARIO_VECTORS_DIR={a.scenario_vectors or ''}"], stdout=subprocess.DEVNULL)
    run([CMAKE, "--build", a.build, "-j", JOBS])


# ---------------------------------------------------------------------------------------------
def symbol_address(nm, image, name):
    out = subprocess.run([nm, image], check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[2] == name:
            return "0x" + parts[0]
    raise SystemExit(f"{image}: no symbol {name}")


def decode(token):
    bits = int(token, 16)
    if len(token) == 10:
        return struct.unpack("<f", struct.pack("<I", bits))[0]
    return struct.unpack("<d", struct.pack("<Q", bits))[0]


def parse_output(text):
    steps, info = [], {}
    for line in text.splitlines():
        p = line.split()
        if not p:
            continue
        if p[0] == "step":
            steps.append({"label": p[1], "set": p[2], "status": p[3], "newton": int(p[4]), "gradient": int(p[5]),
                          "bound": decode(p[6]), "thrust": [decode(x) for x in p[7:]], "line": line})
        elif p[0] == "#" and len(p) == 3 and p[1] in ("stack_used_bytes", "step_stack_bytes", "workspace_bytes",
                                                       "failures"):
            info[p[1]] = int(p[2])
        elif p[0] == "#" and p[1] == "controller":
            info["scalar"] = p[4]
        elif p[0] == "#" and len(p) >= 4 and p[1] == "path":
            info.setdefault("paths", {})[p[2]] = p[3]
        elif p[0] == "#" and p[1] == "rows_caps":
            info["rows_caps"] = {p[i]: int(p[i + 1]) for i in range(2, len(p) - 1, 2)}
    return steps, info


def static_stack(ci_files, entry_regex):
    """Worst static stack depth from the entry through the GCC call graphs (-fcallgraph-info=su)."""
    frames, edges, names, dynamic = {}, {}, {}, set()
    node = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
    edge = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
    for path in ci_files:
        with open(path) as f:
            for line in f:
                m = node.search(line)
                if m:
                    label = m.group(2).split("\\n")
                    names[m.group(1)] = label[0]
                    for part in label:
                        s = re.match(r"(\d+) bytes \((\w+)", part)
                        if s:
                            frames[m.group(1)] = int(s.group(1))
                            if s.group(2) != "static":
                                dynamic.add(m.group(1))
                m = edge.search(line)
                if m:
                    edges.setdefault(m.group(1), set()).add(m.group(2))
    memo, external = {}, set()

    def depth(n, seen):
        if n in memo:
            return memo[n]
        if n in seen:
            return 0  # recursion (none expected)
        if n not in frames:
            external.add(n)
        best = max((depth(c, seen | {n}) for c in edges.get(n, ())), default=0)
        memo[n] = frames.get(n, 0) + best
        return memo[n]

    entries = [n for n, label in names.items() if re.search(entry_regex, label)]
    if not entries:
        return None
    worst = max(entries, key=lambda n: depth(n, frozenset()))
    reach, stack = set(), [worst]
    while stack:
        n = stack.pop()
        if n not in reach:
            reach.add(n)
            stack.extend(edges.get(n, ()))
    return {"bytes": depth(worst, frozenset()), "dynamic": sorted(names.get(n, n) for n in reach & dynamic),
            "external": sorted(n for n in reach if n not in frames)}


def footprint(t, image):
    out = subprocess.run([t.tool("size"), "-B", image], check=True, capture_output=True, text=True).stdout
    text, data, bss = (int(x) for x in out.splitlines()[1].split()[:3])
    nm = subprocess.run([t.tool("nm"), "-S", "-C", image], check=True, capture_output=True, text=True).stdout
    problem_data = 0
    for line in nm.splitlines():
        p = line.split(None, 3)
        if len(p) == 4 and p[2] in "rR" and "holdfast::generated::" in p[3]:
            problem_data += int(p[1], 16)
    return {"text": text, "data": data, "bss": bss, "flash": text + data, "ram": data + bss,
            "problem_data": problem_data}


def plugin_argument(t, image, plugin, counts_file):
    """QEMU's -plugin argument: the instruction-count plugin between the image's two markers
    (None on the host)."""
    if not t.qemu:
        return None
    begin = symbol_address(t.tool("nm"), image, "hf_marker_begin")
    end = symbol_address(t.tool("nm"), image, "hf_marker_end")
    return f"{plugin},begin={begin},end={end},out={counts_file}"


def image_command(t, image, plugin):
    """The command line that runs an image on its target: QEMU (system or user mode, with the
    instruction-count plugin `plugin`) or the host."""
    if t.kind == "qemu-system":
        return [t.qemu, "-M", t.board, "-display", "none", "-monitor", "none", "-serial", "none",
                "-chardev", "stdio,id=semihosting", "-semihosting-config", "enable=on,target=native,chardev=semihosting",
                "-plugin", plugin, "-kernel", image]
    if t.kind == "qemu-user":
        return [t.qemu, "-plugin", plugin, image]
    return [image]


ROWS_SETS = ("rows_hard", "rows_soft", "rows_relaxed", "rows_full_box", "rows_full_rows")


def rows_worst_case(steps, info):
    """A constrained controller's worst case from its measured parts (scenario_steps.cpp, RowsWorstCase).
    The step's rows solves share one budget B of iterations (caps["budget"]): the step with the hard solve
    stopped at once and the box fallback at both caps (set cap_box), plus the set-up and first iterations of
    every other rows solve the step can run (each measured capped at 1), plus (B - the iterations cap_box
    ran) times the most expensive iteration of any of its rows solves. An iteration's cost is the
    difference between the same solve capped at j + 1 and at j. Two figures: the most expensive iteration
    over the recorded QPs and the full working sets (`bound`, the count at the caps), and over the recorded
    QPs only (`bound_recorded`). None when the run has no rows measurements."""
    caps = info.get("rows_caps")
    # cap_box steps that reached the box fallback at its gradient cap (a hard QP that its first
    # iteration solves ends the step before the fallback)
    cap_box = {s["label"]: s for s in steps if s["set"] == "cap_box" and "instructions" in s and caps and
               s["gradient"] == caps.get("box_gradient")}
    if not caps or not cap_box:
        return None
    runs = {}  # (set, step, solve) -> {cap: (iterations, active, instructions)}
    for s in steps:
        if s["set"] in ROWS_SETS and "instructions" in s:
            k, solve, cap = s["label"].rsplit("_", 2)
            runs.setdefault((s["set"], k, solve), {})[int(cap)] = (s["newton"], s["gradient"], s["instructions"])
    for by_cap in runs.values():
        # The solve at its real cap that ended by itself after I iterations is the solve capped at I.
        top = max(by_cap)
        if by_cap[top][0] < top and by_cap[top][0] not in by_cap:
            by_cap[by_cap[top][0]] = by_cap[top]
    per_iteration = {}  # (solve, "recorded"|"full") -> {"cost", "active", "where"}
    for (group, k, solve), by_cap in runs.items():
        kind = "full" if group.startswith("rows_full") else "recorded"
        for cap in sorted(by_cap):
            if cap + 1 not in by_cap:
                continue
            (it0, _, c0), (it1, active, c1) = by_cap[cap], by_cap[cap + 1]
            if it1 <= it0:
                continue
            cost = (c1 - c0) / (it1 - it0)
            best = per_iteration.get((solve, kind))
            if best is None or cost > best["cost"]:
                per_iteration[(solve, kind)] = {"cost": cost, "active": active, "where": f"{group} {k} iteration {it1}"}
    solves = ["hard"] + [n for n in ("soft", "relaxed") if caps.get(n)]
    result = {"caps": caps, "cap_box_max": max(s["instructions"] for s in cap_box.values()), "per_iteration": {},
              "solves": solves}
    for solve in solves:
        rec = per_iteration.get((solve, "recorded"))
        full = per_iteration.get((solve, "full"))
        result["per_iteration"][solve] = {"recorded": rec, "full": full}
    for figure, kinds in (("bound", ("recorded", "full")), ("bound_recorded", ("recorded",))):
        costs = {}
        for solve in solves:
            found = [per_iteration[(solve, kind)]["cost"] for kind in kinds if (solve, kind) in per_iteration]
            if found:
                costs[solve] = max(found)
        per_step = []
        for k, box in cap_box.items():
            base, setup = {}, {}
            for solve in solves:
                first = runs.get((f"rows_{solve}", k, solve), {}).get(1)
                if first is None:
                    break
                base[solve] = first[0]  # iterations of the solve capped at 1 (the slacks' initial bounds too)
                setup[solve] = first[2]  # its instructions: set-up and those first iterations
            else:
                per_step.append({"step": k, "cap_box": box["instructions"], "base": base, "setup": setup})
        if len(costs) < len(solves) or not per_step:
            result[figure] = None
            continue
        worst = None
        dearest = max(costs.values())
        for e in per_step:
            parts = {"cap_box": e["cap_box"]}
            for solve in solves[1:]:  # set-up and first iterations, beyond the hard solve's in cap_box
                parts[solve] = e["setup"][solve]
            parts["budget"] = round(max(caps["budget"] - e["base"]["hard"], 0) * dearest)
            total = sum(parts.values())
            if worst is None or total > worst["instructions"]:
                worst = {"instructions": total, "step": e["step"], "parts": parts}
        worst["costs"] = {solve: round(c) for solve, c in costs.items()}
        worst["per_step"] = per_step
        result[figure] = worst
    return result


def rows_summary_lines(rows, t, sample_time):
    """Text lines of rows_worst_case() for the logs."""
    lines = []
    c = rows["caps"]
    lines.append(f"  constrained worst case: rows budget {c['budget']} ({' + '.join(rows['solves'])})" +
                 f", box {c.get('box_newton')} Newton / {c.get('box_gradient')} gradient; cap_box (rows stopped at once, box fallback "
                 f"at its caps) max {rows['cap_box_max']}")
    for solve, d in rows["per_iteration"].items():
        text = []
        for kind in ("recorded", "full"):
            if d[kind]:
                text.append(f"{kind} {d[kind]['cost']:.0f} (active {d[kind]['active']}, {d[kind]['where']})")
        lines.append(f"  {solve} rows solve: most expensive iteration " + "; ".join(text))
    for figure, title in (("bound", "at the caps"), ("bound_recorded", "at the caps, iterations as the recorded QPs'")):
        b = rows.get(figure)
        if not b:
            continue
        line = f"  {title}: {b['instructions']} instructions (step {b['step']}: " + ", ".join(f"{k} {v}" for k, v in b["parts"].items()) + ")"
        if t.clock_mhz:
            lo, hi = (b["instructions"] * x / (t.clock_mhz * 1e6) for x in t.cpi)
            line += f" = {lo * 1e3:.3g}-{hi * 1e3:.3g} ms = {100 * lo / sample_time:.3g}-{100 * hi / sample_time:.3g} % of the sample time"
        lines.append(line)
    return lines


def first_line(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True).stdout.splitlines()[0].strip()
    except (OSError, IndexError):
        return None


def cmd_run(a):
    t = TARGETS[a.target]
    image = os.path.join(a.images, f"{a.image}_{a.controller}")
    os.makedirs(a.results, exist_ok=True)
    stem = os.path.join(a.results, f"{a.target}_{a.controller}")
    counts_file = stem + ".icount"
    remove_results(a.results, *(f"{a.target}_{a.controller}{ext}" for ext in (".json", ".txt", ".icount")))
    plugin = plugin_argument(t, image, a.plugin, counts_file)
    cmd = image_command(t, image, plugin)
    log("+ " + " ".join(cmd))
    try:
        p = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=a.timeout)
    except subprocess.TimeoutExpired:
        raise SystemExit(f"FAIL {a.target} {a.controller}: no exit within {a.timeout} s")
    with open(stem + ".txt", "w") as f:
        f.write(p.stdout)
    if p.stderr.strip():
        log(p.stderr.strip())
    steps, info = parse_output(p.stdout)
    problems = [line for line in p.stdout.splitlines() if line.startswith("FAIL") or "FAULT" in line]
    ok = True
    if p.returncode != 0:
        log(f"FAIL {a.target} {a.controller}: exit status {p.returncode}")
        ok = False
    for line in sorted(set(problems)):
        log(line)
    # Instruction counts: region 0 is the empty calibration region, then one per step line.
    if plugin:
        with open(counts_file) as f:
            regions = [int(l.split()[1]) for l in f if l.startswith("region")]
        if len(regions) != len(steps) + 1:
            log(f"FAIL {a.target} {a.controller}: {len(regions)} counted regions for {len(steps)} steps")
            ok = False
        else:
            for s, r in zip(steps, regions[1:]):
                s["instructions"] = r - regions[0]
    # Comparison with the host: bit for bit (tolerance zero), or for SIMD builds within the sum of
    # the two certified bounds (both are within their bound of the same U*, so their first stages
    # differ by at most that).
    compare = None
    if a.reference:
        ref_steps, _ = parse_output(open(a.reference).read())
        mismatch = [(s, r) for s, r in zip(steps, ref_steps) if s["line"] != r["line"]]
        diff = max((abs(x - y) for s, r in mismatch for x, y in zip(s["thrust"], r["thrust"])), default=0.0)
        beyond = [s["label"] for s, r in zip(steps, ref_steps)
                  if s["label"] != r["label"] or
                  not max(abs(x - y) for x, y in zip(s["thrust"], r["thrust"])) <= s["bound"] + r["bound"]]
        ratio = max((max(abs(x - y) for x, y in zip(s["thrust"], r["thrust"])) / (s["bound"] + r["bound"])
                     for s, r in mismatch if s["bound"] + r["bound"] > 0), default=0.0)
        compare = {"identical": not mismatch and len(steps) == len(ref_steps), "differing_steps": len(mismatch),
                   "max_abs_thrust_diff": diff, "mode": "bit-exact" if t.exact else "certified",
                   "beyond_certified": beyond, "max_diff_over_bounds": ratio,
                   "iteration_differences": sum((s["newton"], s["gradient"]) != (r["newton"], r["gradient"])
                                                for s, r in zip(steps, ref_steps))}
        if len(steps) != len(ref_steps):
            ok = False
            log(f"FAIL {a.target} {a.controller}: {len(steps)} steps, the host has {len(ref_steps)}")
        elif compare["identical"]:
            log(f"PASS {a.target} {a.controller}: {len(steps)} steps bit-identical to the host")
        elif t.exact:
            ok = False
            log(f"FAIL {a.target} {a.controller}: {len(mismatch)} of {len(steps)} steps differ from the host "
                f"(max |thrust diff| {diff:.3g} N); first: {mismatch[0][0]['line']}")
        elif beyond:
            ok = False
            log(f"FAIL {a.target} {a.controller}: {len(beyond)} steps differ from the host by more than the two "
                f"certified bounds: {' '.join(beyond[:5])}")
        else:
            log(f"PASS {a.target} {a.controller}: {len(mismatch)} of {len(steps)} steps differ from the host in the "
                f"last bits (SIMD), max |thrust diff| {diff:.3g} N, at most {ratio:.2f} of the two certified bounds")
    result = {"target": a.target, "controller": a.controller, "steps": steps, "info": info, "compare": compare,
              "exit": p.returncode, "ok": ok, "compiler": first_line([t.tool("gcc"), "--version"]),
              "emulator": first_line([t.qemu, "--version"]) if t.qemu else None}
    if t.bare_metal:
        result["footprint"] = footprint(t, os.path.join(a.images, f"footprint_{a.controller}"))
        stack = info.get("step_stack_bytes")
        if stack is None or stack > STACK_BUDGET:
            log(f"FAIL {a.target} {a.controller}: a step used {stack} bytes of stack (budget {STACK_BUDGET})")
            ok = False
        else:
            log(f"PASS {a.target} {a.controller}: at most {stack} bytes of stack per step (budget {STACK_BUDGET}); "
                f"whole test image {info.get('stack_used_bytes')}")
    if a.package_build:
        ci = glob.glob(os.path.join(a.package_build, "generated", a.controller, "**", "*.ci"), recursive=True)
        # The entry a firmware calls: Step(), and StepWithReadings() for a controller with an estimator.
        result["static_stack"] = static_stack(ci, rf"holdfast::generated::{a.controller}::(Step|StepWithReadings)\(")
    rows = rows_worst_case(steps, info)
    if rows:
        result["rows"] = rows
        for line in rows_summary_lines(rows, t, SAMPLE_TIME):
            log(line)
    if t.qemu and "rows_caps" in info and not (rows and rows.get("bound")):
        log(f"FAIL {a.target} {a.controller}: a constrained controller without its worst case at the caps (no cap_box step "
            f"at the box caps, or a rows solve without its iteration costs)")
        ok = False
    result["ok"] = ok
    write_result(a.results, f"{a.target}_{a.controller}", result)
    counted = [s["instructions"] for s in steps if "instructions" in s]
    if counted:
        log(f"{a.target} {a.controller}: instructions per step median {statistics.median(counted):.0f}, "
            f"max {max(counted)}")
    return 0 if ok else 1


# ---------------------------------------------------------------------------------------------
def symbols_of(nm, path, undefined_only=False):
    cmd = [nm, "-u" if undefined_only else "-A", path]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    names = set()
    for line in out.splitlines():
        p = line.split()
        if p and not line.endswith(":"):
            names.add(p[-1])
    return names


def objects(build, target):
    """Object files of a CMake target (.o, or .obj for the Generic platform)."""
    pattern = os.path.join(build, "CMakeFiles", f"{target}.dir", "**", "*.o")
    return sorted(glob.glob(pattern, recursive=True) + glob.glob(pattern + "bj", recursive=True))


def forbidden(names):
    return sorted(n for n in names if HEAP.match(n) or CXX_RUNTIME.match(n))


def referencing_functions(objdump, path, names):
    """{symbol: [demangled functions whose code has a relocation against it]} for `names` in `path`."""
    out = subprocess.run([objdump, "-dr", path], capture_output=True, text=True).stdout
    found, function = {}, None
    header = re.compile(r"^[0-9a-f]+ <(.+)>:$")
    for line in out.splitlines():
        m = header.match(line)
        if m:
            function = m.group(1)
            continue
        if "R_" in line and function:
            target = re.split(r"[\s+\-]", line.split("R_", 1)[1].split(None, 1)[-1].strip())[0]
            if target in names:
                found.setdefault(target, set()).add(function)
    return {sym: sorted(funcs) for sym, funcs in found.items()}


def demangle(names):
    """Demangled function names without return type, arguments and nested template arguments."""
    text = subprocess.run(["c++filt"], input="\n".join(names), capture_output=True, text=True).stdout
    out = []
    for name in text.split("\n")[: len(names)]:
        name, depth, cut, space = shorten(name, width=10**6), 0, None, -1
        for i, ch in enumerate(name):
            depth += ch in "<(" and 1 or 0
            depth -= ch in ">)" and 1 or 0
            if depth == 0 and ch == " " and cut is None:
                space = i
            if ch == "(" and depth == 1 and cut is None:
                cut = i
        out.append(name[space + 1: cut] if cut is not None else name)
    return out


def call_sites(ci_files, functions):
    """The functions that call the given mangled functions (where Eigen's code was inlined), from the
    GCC call graphs of the package build (-fcallgraph-info)."""
    edge = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)" label: "([^"]+)"')
    callers = {}
    for path in ci_files:
        with open(path) as f:
            for line in f:
                m = edge.search(line)
                if m and m.group(2).split(":")[-1] in functions:
                    callers.setdefault(m.group(1).split(":")[-1], set()).add(re.sub(r"^.*/", "", m.group(3)))
    names = sorted(callers)
    return demangle(names)


def shorten(name, width=160):
    """A demangled name with template arguments below the first level elided, cut to `width`."""
    out, depth = [], 0
    for ch in name:
        if ch == "<":
            depth += 1
            if depth == 2:
                out.append("<…>")
            if depth >= 2:
                continue
        elif ch == ">":
            depth -= 1
            if depth >= 1:
                continue
        elif depth >= 2:
            continue
        out.append(ch)
    text = "".join(out)
    return text if len(text) <= width else text[: width - 1] + "…"


def cmd_symbols(a):
    t = TARGETS[a.target]
    remove_results(a.results, f"symbols_{a.target}.json")
    nm = t.tool("nm")
    ok = True
    result = {"target": a.target, "checked": [], "violations": {}, "soft_double": {}}
    checks = []  # (path, what)
    for lib in sorted(glob.glob(os.path.join(a.prefix, "lib*", "**", "*.a"), recursive=True)):
        checks.append((lib, "controller library (all symbols)"))
    for image in sorted(glob.glob(os.path.join(a.images, "target_test_*")) + glob.glob(os.path.join(a.images, "scenario_steps_*")) +
                        glob.glob(os.path.join(a.images, "footprint_*"))):
        if os.path.splitext(image)[1]:
            continue
        if t.bare_metal:
            checks.append((image, "linked image (all symbols, libc and libgcc included)"))
        else:  # static glibc has its own malloc: check the image's own objects
            name = os.path.basename(image)
            for obj in objects(a.images, name):
                checks.append((obj, f"object of {name}"))
    if not t.bare_metal:
        for obj in objects(a.images, "holdfast_target_platform"):
            checks.append((obj, "platform object"))
    if not any(p.endswith(".a") for p, _ in checks):
        log(f"FAIL {a.target}: no installed controller library under {a.prefix}")
        ok = False
    for path, what in checks:
        bad = forbidden(symbols_of(nm, path))
        rel = os.path.relpath(path, a.images if path.startswith(a.images) else a.prefix)
        m = re.match(r"CMakeFiles/(\w+)\.dir/.*/([^/]+)$", rel)
        if m:  # an object: name it by its target, without the build's absolute path
            rel = f"{m.group(1)}/{m.group(2)}"
        result["checked"].append(rel)
        if bad:
            ok = False
            result["violations"][rel] = bad
            log(f"FAIL {a.target} {rel} ({what}): {' '.join(bad)}")
            if path.endswith((".a", ".o", ".obj")):  # (linked images: their objects say where)
                where = referencing_functions(t.tool("objdump"), path, set(bad))
                ci = glob.glob(os.path.join(a.package_build, "**", "*.ci"), recursive=True) if a.package_build else []
                detail = {}
                for sym, funcs in where.items():
                    sites = call_sites(ci, set(funcs))
                    detail[sym] = [f"{fn}" + (f", called from {'; '.join(sites)}" if sites else "")
                                   for fn in demangle(funcs)]
                    for line in detail[sym]:
                        log(f"     {sym} referenced from {line}")
                result.setdefault("referenced_from", {})[rel] = detail
        else:
            log(f"PASS {a.target} {rel} ({what}): no heap, exception or C++-runtime symbol")
        if path.endswith(".a"):
            soft = sorted(n for n in symbols_of(nm, path, undefined_only=True) if SOFT_DOUBLE.match(n))
            if soft and t.name == "m4":
                result["soft_double"][rel] = soft
                log(f"INFO {a.target} {rel}: double in software: {' '.join(soft)}")
                # A float controller computes in float: only the widening of its bound into
                # StepInfo::optimality (a double) may call a double helper.
                arithmetic = [n for n in soft if n not in SOFT_DOUBLE_ALLOWED]
                if arithmetic:
                    ok = False
                    result["violations"].setdefault(rel, []).extend(arithmetic)
                    log(f"FAIL {a.target} {rel}: double arithmetic in software on a single-precision FPU: "
                        f"{' '.join(arithmetic)} (compute in the controller's Scalar; only {', '.join(SOFT_DOUBLE_ALLOWED)} "
                        f"is allowed)")
    # The check must catch a real violation.
    probe = objects(a.images, "holdfast_heap_probe")
    caught = forbidden(symbols_of(nm, probe[0])) if probe else []
    if not caught:
        log(f"FAIL {a.target}: the negative probe heap_probe.cpp was not flagged")
        ok = False
    else:
        log(f"PASS {a.target}: negative probe flagged ({' '.join(caught)})")
    result["probe"] = caught
    result["ok"] = ok
    write_result(a.results, f"symbols_{a.target}", result)
    return 0 if ok else 1


# ---------------------------------------------------------------------------------------------
def cmd_float(a):
    remove_results(a.results, "float_vs_double.json")
    write_result(a.results, "started_float_vs_double", {})
    current = run_id(a.results)
    d = json.load(open(os.path.join(a.results, "host_koch2017.json")))
    f = json.load(open(os.path.join(a.results, "host_koch2017_float.json")))
    if d.get("run") != current or f.get("run") != current:
        log(f"FAIL float vs double: the host results are not from this run ({current})")
        return 1
    rows, worst = [], 0.0
    ds = {s["label"]: s for s in d["steps"]}
    for s in f["steps"]:
        r = ds.get(s["label"])
        if r is None or s["set"] in ("check",):
            continue
        diff = max(abs(x - y) for x, y in zip(s["thrust"], r["thrust"]))
        rows.append({"label": s["label"], "set": s["set"], "diff": diff, "float_status": s["status"],
                     "double_status": r["status"], "float_bound": s["bound"], "double_bound": r["bound"]})
        if not s["set"].startswith("cap_"):
            worst = max(worst, diff)
    normal = [r for r in rows if not r["set"].startswith("cap_")]
    bad = [r for r in normal if not r["diff"] <= FLOAT_TOLERANCE]
    summary = {"tolerance": FLOAT_TOLERANCE, "steps": len(normal), "max_abs_diff": worst,
               "worst": max(normal, key=lambda r: r["diff"])["label"] if normal else None,
               "max_abs_diff_cap": max((r["diff"] for r in rows if r["set"].startswith("cap_")), default=0.0),
               "float_not_converged": sum(r["float_status"] != "converged" for r in normal),
               "double_not_converged": sum(r["double_status"] != "converged" for r in normal),
               "by_set": {}}
    for name in sorted({r["set"] for r in rows}):
        sel = [r["diff"] for r in rows if r["set"] == name]
        summary["by_set"][name] = {"steps": len(sel), "max_abs_diff": max(sel), "median_abs_diff": statistics.median(sel)}
    write_result(a.results, "float_vs_double", {"summary": summary, "rows": rows})
    for name, s in summary["by_set"].items():
        log(f"{name}: {s['steps']} steps, max |thrust_float - thrust_double| {s['max_abs_diff']:.3g} N, "
            f"median {s['median_abs_diff']:.3g} N")
    if bad:
        for r in bad:
            log(f"FAIL {r['label']}: |thrust_float - thrust_double| = {r['diff']:.3g} N > {FLOAT_TOLERANCE} N")
        return 1
    log(f"PASS float vs double: {len(normal)} steps within {FLOAT_TOLERANCE} N (max {worst:.3g} N at {summary['worst']})")
    return 0


def cmd_consumer(a):
    generator = ["-G", "Ninja"] if shutil.which("ninja") else []
    run([CMAKE, "-S", a.source, "-B", a.build, *generator, "-DCMAKE_BUILD_TYPE=Release",
         f"-DCMAKE_PREFIX_PATH={a.prefix}"], stdout=subprocess.DEVNULL)
    run([CMAKE, "--build", a.build, "-j", JOBS])
    for name in ("firmware_consumer", "firmware_consumer_estimator"):
        p = subprocess.run([os.path.join(a.build, name)], capture_output=True, text=True, timeout=60)
        log(p.stdout.strip())
        if p.returncode != 0:
            log(f"FAIL {name}: exit status {p.returncode}\n{p.stderr}")
            return 1
        log(f"PASS {name} built against the installed package and ran")
    return 0


def cmd_skip(a):
    present = [tool for tool in a.tools if shutil.which(tool)]
    if a.tools and len(present) == len(a.tools):
        log(f"FAIL: {' '.join(a.tools)} are installed now: re-run cmake to enable the checks")
        return 1
    log(f"SKIPPED: {a.reason}")
    return SKIP


# ---------------------------------------------------------------------------------------------
def source_state():
    """The commit measured, and the measured sources that differ from it (runtime/, the controllers)."""
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    git = ["git", "-C", root]
    try:
        commit = subprocess.run(git + ["rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                                check=True).stdout.strip()
        dirty = subprocess.run(git + ["status", "--porcelain", "--", "runtime", "generated/koch2017",
                                      "generated/koch2017_float", "generated/koch2017_estimator",
                                      "generated/koch2017_estimator_float", "generated/koch2017_pitch_envelope",
                                      "generated/koch2017_depth_ceiling", "generated/koch2017_pitch_envelope_float",
                                      "tests/targets", "cmake"],
                               capture_output=True, text=True, check=True).stdout.split("\n")
    except (OSError, subprocess.CalledProcessError):
        return None
    return {"commit": commit, "dirty": [line[3:] for line in dirty if line.strip()]}


def cmd_clean(a):
    shutil.rmtree(a.results, ignore_errors=True)
    write_run(a.results)
    log(f"results: {a.results} emptied, run {run_id(a.results)}")
    return 0


def cmd_report(a):
    import report  # tests/targets/report.py: the document text
    with open(a.expected) as f:
        expected = json.load(f)  # written by tests/targets/CMakeLists.txt: the configured targets
    run_file = os.path.join(a.results, "run.json")
    run = json.load(open(run_file)) if os.path.exists(run_file) else {"run": None, "source": None}
    current, by_name = {}, {}
    for path in sorted(glob.glob(os.path.join(a.results, "*.json"))):
        name = os.path.basename(path)[:-5]
        if name == "run":
            continue
        r = json.load(open(path))
        if run["run"] is None or r.get("run") != run["run"]:
            log(f"STALE {os.path.basename(path)}: from run {r.get('run')}, not this run ({run['run']}); not used")
            continue
        by_name[name] = r
    for name, r in by_name.items():
        if not name.startswith(("symbols_", "started_", "float_vs_double")):
            current[(r["target"], r["controller"])] = r
    symbols = {name[len("symbols_"):]: r for name, r in by_name.items() if name.startswith("symbols_")}
    fvd = by_name["float_vs_double"]["summary"] if "float_vs_double" in by_name else None

    # What this run had to produce: every result of each target it started (its package step ran)
    # and of the float comparison if that started. Configured targets it did not start, and
    # targets whose tools are absent, make the report incomplete (skipped), never passed.
    misses, skipped, not_run = [], {}, []
    for t, e in expected["targets"].items():
        if "skipped" in e:
            skipped[t] = e["skipped"]
        elif f"started_{t}" not in by_name:
            not_run.append(t)
        else:
            for c in e["controllers"]:
                if (t, c) not in current:
                    misses.append(f"{t} {c}: no result from targets_run_{t}_{c} in this run (it failed to run, or its "
                                  f"package or image step failed)")
            if t not in symbols:
                misses.append(f"{t}: no result from targets_symbols_{t} in this run")
    if expected.get("float_vs_double"):
        if "started_float_vs_double" not in by_name:
            not_run.append("float_vs_double")
        elif fvd is None:
            misses.append("float vs double: no result from targets_float_vs_double in this run")
    if not any(name.startswith("started_") for name in by_name):
        misses.append(f"no check ran in this run ({run['run']}): run the targets_* tests (scripts/targets)")
    text, misses = report.render(TARGETS, results=current, symbols=symbols, fvd=fvd, budget=STACK_BUDGET,
                                 sample_time=SAMPLE_TIME, float_tolerance=FLOAT_TOLERANCE, flags=FLAGS,
                                 source=run["source"], misses=misses, skipped=skipped, not_run=not_run)
    with open(a.out, "w") as f:
        f.write(text)
    log(f"wrote {a.out}")
    for m in misses:
        log(f"MISSED {m}")
    for t, reason in skipped.items():
        log(f"SKIPPED {t}: {reason}")
    for t in not_run:
        log(f"NOT RUN {t}: configured, but its checks did not run in this run")
    if a.check and misses:
        return 1
    if a.check and (skipped or not_run):
        log("SKIPPED: the report is incomplete (see above); it passes only when every configured target ran")
        return SKIP
    return 0


# ---------------------------------------------------------------------------------------------
def default_path(*candidates):
    """The first existing path among the candidates (source tree, then installed layout)."""
    for c in candidates:
        if os.path.exists(c):
            return os.path.abspath(c)
    return None


def cmd_count(a):
    t = TARGETS[a.target]
    here = os.path.dirname(os.path.abspath(__file__))
    source = a.source or os.path.join(here, "firmware")
    toolchains = a.toolchains or default_path(os.path.join(here, "..", "..", "cmake", "toolchains"), os.path.join(here, "toolchains"))
    plugin = a.plugin or default_path(os.path.join(here, "libholdfast_icount.so"))
    missing = [tool for tool in ([t.tool("gcc"), t.tool("nm"), t.tool("size")] if t.qemu else []) + ([t.qemu] if t.qemu else [])
               if shutil.which(tool) is None]
    if missing:
        log(f"SKIPPED: target {a.target}: {' '.join(missing)} not found (holdfast's scripts/setup --cross installs them)")
        return SKIP
    if t.qemu and not plugin:
        raise SystemExit("count: no instruction-count plugin. Fix: give --plugin <libholdfast_icount.so>")
    name = os.path.basename(os.path.normpath(a.controller_dir))
    build = os.path.join(a.work, "images")
    run([CMAKE, "-S", source, "-B", build, *cmake_common(t, toolchains),
         f"-DHOLDFAST_TARGET_RUNTIME_INCLUDE={os.path.join(a.prefix, 'include')}",
         f"-DHOLDFAST_TARGET={a.target}", f"-DHOLDFAST_TARGET_CONTROLLER_DIR={a.controller_dir}",
         f"-DHOLDFAST_TARGET_SCENARIO_VECTORS={a.vectors}"], stdout=subprocess.DEVNULL)
    images = [f"scenario_steps_{name}"] + ([f"footprint_{name}"] if t.bare_metal else [])
    run([CMAKE, "--build", build, "-j", JOBS, "--target", *images], stdout=subprocess.DEVNULL)
    image = os.path.join(build, images[0])
    counts_file = os.path.join(a.work, f"{a.target}_{name}.icount")
    if os.path.exists(counts_file):
        os.remove(counts_file)
    cmd = image_command(t, image, plugin_argument(t, image, plugin, counts_file))
    p = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=a.timeout)
    with open(os.path.join(a.work, f"{a.target}_{name}.txt"), "w") as f:
        f.write(p.stdout)
    steps, info = parse_output(p.stdout)
    for line in p.stdout.splitlines():
        if line.startswith("FAIL"):
            log(line)
    ok = p.returncode == 0
    if t.qemu:
        with open(counts_file) as f:
            regions = [int(l.split()[1]) for l in f if l.startswith("region")]
        if len(regions) != len(steps) + 1:
            raise SystemExit(f"FAIL count {a.target} {name}: {len(regions)} counted regions for {len(steps)} steps")
        for s_, r in zip(steps, regions[1:]):
            s_["instructions"] = r - regions[0]
    result = {"target": a.target, "controller": name, "sample_time_s": a.sample_time, "info": info, "ok": ok,
              "compiler": first_line([t.tool("gcc") if t.qemu else "g++", "--version"])}
    log(f"{t.title}: {name}, {sum(s_['set'] == 'scenario' for s_ in steps)} steps of its run"
        f"{'' if ok else ' - FAILED (see the FAIL lines)'}")
    if t.bare_metal:
        fp = footprint(t, os.path.join(build, f"footprint_{name}"))
        result["footprint"] = fp
        log(f"  footprint image: flash {fp['flash']} B (controller data {fp['problem_data']} B), RAM {fp['ram']} B "
            f"(workspace {info.get('workspace_bytes')} B); stack per step {info.get('step_stack_bytes')} B")
    for group, title in (("scenario", "in order, warm start"), ("cap", "every solve at both iteration caps"),
                         ("cap_box", "constrained: every rows solve stopped at once, the box fallback at both caps"),
                         ("cap_estimated", "StepWithReadings, worst-case readings, every solve at both caps"),
                         ("estimator", "the estimator alone (update + predict), worst-case readings")):
        counted = [s_["instructions"] for s_ in steps if s_["set"] == group and "instructions" in s_]
        if not counted:
            continue
        med, worst = statistics.median(counted), max(counted)
        result[group] = {"median": med, "max": worst}
        line = f"  {title}: instructions per step median {med:.0f}, max {worst}"
        if t.clock_mhz:
            lo, hi = (worst * c / (t.clock_mhz * 1e6) for c in t.cpi)
            line += (f"; at {t.clock_mhz} MHz and {t.cpi[0]}-{t.cpi[1]} cycles per instruction the max takes "
                     f"{lo * 1e3:.3g}-{hi * 1e3:.3g} ms = {100 * lo / a.sample_time:.3g}-{100 * hi / a.sample_time:.3g} % "
                     f"of the {a.sample_time} s sample time")
            result[group]["max_percent_of_sample"] = [100 * lo / a.sample_time, 100 * hi / a.sample_time]
        log(line)
    rows = rows_worst_case(steps, info) if t.qemu else None
    if rows:
        result["rows"] = rows
        for line in rows_summary_lines(rows, t, a.sample_time):
            log(line)
    if "estimator" in result and ("cap" in result or "cap_estimated" in result):
        # The step's and the estimator's worst cases fall on different calls: budget their sum.
        bound = max(result[g]["max"] for g in ("cap", "cap_estimated") if g in result) + result["estimator"]["max"]
        result["estimated_bound"] = bound
        line = f"  bound for StepWithReadings (step at the caps + the estimator alone): {bound} instructions"
        if t.clock_mhz:
            lo, hi = (bound * c / (t.clock_mhz * 1e6) for c in t.cpi)
            line += f" = {lo * 1e3:.3g}-{hi * 1e3:.3g} ms = {100 * lo / a.sample_time:.3g}-{100 * hi / a.sample_time:.3g} % of the sample time"
        log(line)
    with open(os.path.join(a.work, f"{a.target}_{name}.json"), "w") as f:
        json.dump(result, f, indent=1)
    return 0 if ok else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("clean")
    p.add_argument("--results", required=True)
    p = sub.add_parser("package")
    p.add_argument("--target", required=True, choices=TARGETS)
    p.add_argument("--source", required=True)
    p.add_argument("--build", required=True)
    p.add_argument("--prefix", required=True)
    p.add_argument("--controllers", default="")
    p.add_argument("--all", action="store_true", help="build and install every controller")
    p.add_argument("--results", required=True)
    p = sub.add_parser("image")
    p.add_argument("--target", required=True, choices=TARGETS)
    p.add_argument("--source", required=True)
    p.add_argument("--toolchains", required=True)
    p.add_argument("--build", required=True)
    p.add_argument("--prefix", required=True)
    p.add_argument("--controllers", required=True)
    p.add_argument("--vectors", required=True)
    p.add_argument("--scenario-controllers", default="", help="controllers stepped on a recorded run (scenario_steps.cpp)")
    p.add_argument("--scenario-vectors", help="folder of <controller>/holdfast_scenario_vectors.hpp")
    p = sub.add_parser("run")
    p.add_argument("--target", required=True, choices=TARGETS)
    p.add_argument("--controller", required=True)
    p.add_argument("--images", required=True)
    p.add_argument("--plugin")
    p.add_argument("--results", required=True)
    p.add_argument("--reference")
    p.add_argument("--package-build")
    p.add_argument("--image", default="target_test", choices=("target_test", "scenario_steps"),
                   help="target_test (the QP test vectors) or scenario_steps (a controller's recorded run: constrained controllers)")
    p.add_argument("--timeout", type=int, default=300)
    p = sub.add_parser("symbols")
    p.add_argument("--target", required=True, choices=TARGETS)
    p.add_argument("--prefix", required=True)
    p.add_argument("--package-build")
    p.add_argument("--images", required=True)
    p.add_argument("--results", required=True)
    p = sub.add_parser("float")
    p.add_argument("--results", required=True)
    p = sub.add_parser("consumer")
    p.add_argument("--source", required=True)
    p.add_argument("--build", required=True)
    p.add_argument("--prefix", required=True)
    p = sub.add_parser("count")
    p.add_argument("--target", required=True, choices=TARGETS)
    p.add_argument("--controller-dir", required=True, help="the controller's generated folder (holdfast-generate --out)")
    p.add_argument("--vectors", required=True, help="holdfast-validate --target-vectors output")
    p.add_argument("--prefix", required=True, help="the installed holdfast (its runtime headers)")
    p.add_argument("--work", required=True, help="build folder and results")
    p.add_argument("--sample-time", type=float, required=True, help="the controller's Ts [s]")
    p.add_argument("--source", help="tests/targets/firmware (default: next to this script)")
    p.add_argument("--toolchains", help="cmake/toolchains (default: found next to this script)")
    p.add_argument("--plugin", help="libholdfast_icount.so (default: next to this script)")
    p.add_argument("--timeout", type=int, default=600)
    p = sub.add_parser("report")
    p.add_argument("--results", required=True)
    p.add_argument("--expected", required=True, help="expected.json of the build (tests/targets/CMakeLists.txt)")
    p.add_argument("--out", required=True)
    p.add_argument("--check", action="store_true")
    p = sub.add_parser("skip")
    p.add_argument("--reason", required=True)
    p.add_argument("--tools", nargs="*", default=[])
    a = ap.parse_args()
    sys.dont_write_bytecode = True  # no __pycache__ in the source tree (report.py is imported)
    for key in ("source", "toolchains", "build", "prefix", "vectors", "scenario_vectors", "images", "plugin", "results", "reference",
                "package_build", "out", "expected", "controller_dir", "work"):
        if getattr(a, key, None):
            setattr(a, key, os.path.abspath(getattr(a, key)))
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    return {"clean": cmd_clean, "package": cmd_package, "image": cmd_image, "run": cmd_run, "symbols": cmd_symbols, "float": cmd_float,
            "consumer": cmd_consumer, "report": cmd_report, "skip": cmd_skip, "count": cmd_count}[a.cmd](a) or 0


if __name__ == "__main__":
    sys.exit(main())
