#!/usr/bin/env python3
"""A site over three hosts, each a network namespace on a bridge (tests/site/netns.py), each
running its own `amdtdc launch --site SITE --host NAME`, talking over UDP between the
namespaces' addresses, discovery by unicast only.

    tests/site/site_test.py loop   20 s realtime: the loop works across the hosts
    tests/site/site_test.py link   the control host's link down for 0.3 s: hold, SAFE, ACTIVE
    tests/site/site_test.py secure a secured site (DDS Security): rogues cannot command or read
    tests/site/site_test.py boot   a secured site installed (amdtdc site install) and booted by a
                                   real systemd per host: READY, watchdog, restart on failure

Exit 0 when every check passed (each failure printed), 1 otherwise, 77 (skipped) where
network namespaces cannot be made (not root), 2 on bad usage.
"""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
AMDTDC = os.environ.get("AMDTDC", os.path.join(ROOT, "build", "bin", "amdtdc"))
ROGUE = os.path.join(os.path.dirname(AMDTDC), "amdtdc-rogue")
BOOT = os.path.join(HERE, "boot.sh")
SYSTEMD = "/lib/systemd/systemd"
NETNS = os.path.join(HERE, "netns.py")
SITE = os.path.join(HERE, "loop-hosts.yaml")
SCENARIO = os.path.join(ROOT, "deploy", "scenarios", "paper-5dof.yaml")
DURATION_S = 20
SKIP = 77
ACTIVE, SAFE = 1, 3

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def netns(*args):
    return subprocess.run([sys.executable, NETNS, *args], capture_output=True, text=True)


def site_hosts():
    out = subprocess.run([AMDTDC, "site", "check", SITE, "--json"], capture_output=True,
                         text=True, check=True)
    return json.loads(out.stdout)


def wait_for_loop(site, out):
    coordinator_log = os.path.join(out, site["coordinator"] + ".log")
    deadline = time.monotonic() + 40
    while time.monotonic() < deadline:
        with open(coordinator_log) as f:
            if "starting the loop" in f.read():
                return True
        time.sleep(0.05)
    return False


def launch_all(site, out, flap_at_s=None, site_file=SITE, during=None):
    """Starts every host's launcher in its namespace; optionally takes the control host's link
    down for 0.3 s flap_at_s after the loop started, or calls during() once the loop runs.
    Returns each host's exit code."""
    procs = {}
    for h in site["hosts"]:
        log = open(os.path.join(out, h["name"] + ".log"), "w")
        procs[h["name"]] = subprocess.Popen(
            ["ip", "netns", "exec", f"amdtdc-{h['name']}", AMDTDC, "launch", "--site", site_file,
             "--host", h["name"], "--config", SCENARIO, "--mode", "realtime", "--duration",
             str(DURATION_S), "--no-figures", "--out", os.path.join(out, h["name"])],
            stdout=log, stderr=subprocess.STDOUT)
    flapped_at = None
    if during is not None:
        check(wait_for_loop(site, out), "the loop started")
        during()
    if flap_at_s is not None:
        wait_for_loop(site, out)
        time.sleep(flap_at_s)
        flapped_at = time.monotonic()
        r = netns("flap", SITE, "control", "0.3")
        check(r.returncode == 0, f"control's link taken down for 0.3 s ({r.stderr.strip()})")
    codes = {}
    for name, p in procs.items():
        try:
            codes[name] = p.wait(timeout=DURATION_S + 90)
        except subprocess.TimeoutExpired:
            p.kill()
            codes[name] = "timeout"
    return codes, flapped_at


def offline(out):
    d = os.path.join(out, "offline")
    subprocess.run([AMDTDC, "simulate", "--config", SCENARIO, "--set",
                    f"sim.duration_s={DURATION_S}", "--out", d, "--no-figures"],
                   check=True, capture_output=True)
    with open(os.path.join(d, "summary.json")) as f:
        return json.load(f)


def common_checks(site, out, codes):
    for name, rc in codes.items():
        check(rc == 0, f"host {name}'s launcher exited 0 (got {rc}; see {out}/{name}.log)")
    path = os.path.join(out, site["coordinator"], "summary.json")
    try:
        with open(path) as f:
            s = json.load(f)
    except (OSError, ValueError) as e:
        check(False, f"the coordinator wrote {path} ({e})")
        return None
    hosts = {h["name"]: h for h in s["site"]["hosts"]}
    check(all(h["reported"] for h in hosts.values()), "every host reported to the coordinator")
    expected = {svc: h["name"] for h in site["hosts"] for svc in h["services"]}
    placed = {p["name"]: p["host"] for p in s["processes"]}
    check(placed == expected, f"summary.json's processes say each one's host ({placed})")
    check(all(isinstance(p["pid"], int) and p["pid"] > 0 for p in s["processes"]),
          "every process has a pid")
    return s


def test_loop(site, out):
    ref = offline(out)
    codes, _ = launch_all(site, out)
    s = common_checks(site, out, codes)
    if s is None:
        return
    loop = s["loop"]
    answered = 1 - loop["lost_commands"] / loop["samples"]
    check(loop["samples"] == DURATION_S * 1000, f"the plant ran every sample ({loop['samples']})")
    check(answered >= 0.999, f"{100 * answered:.3f} % of samples answered (>= 99.9 %; "
          f"{loop['lost_commands']} lost, {loop['late_commands']} late)")
    check(s["controlled"]["stable"], "the loop stayed stable")
    peak, ref_peak = s["normalized_peak_accel"], ref["normalized_peak_accel"]
    rms, ref_rms = s["normalized_rms_accel"], ref["normalized_rms_accel"]
    # The bounds of the single-host main job (deploy/bench.sh mainjob) against offline.
    check(peak <= 1.5 * ref_peak, f"normalised peak {peak:.4f} within 1.5 x offline {ref_peak:.4f}")
    check(rms <= 1.3 * ref_rms, f"normalised RMS {rms:.4f} within 1.3 x offline {ref_rms:.4f}")
    safe = [t for t in s["supervisor"]["transitions"] if t["to"] == "SAFE"]
    check(not safe, f"no SAFE transition ({safe})")
    print(f"latency p50 {loop['latency_us']['p50']:.0f} µs, p99 {loop['latency_us']['p99']:.0f} µs "
          f"across three namespaces")


def plant_record(site, out):
    roof = next(h["name"] for h in site["hosts"] if "plant" in h["services"])
    with open(os.path.join(out, roof, "plant", "plant.csv")) as f:
        return list(csv.DictReader(f))


def test_link(site, out):
    codes, _ = launch_all(site, out, flap_at_s=8.0)
    s = common_checks(site, out, codes)
    if s is None:
        return
    rows = plant_record(site, out)
    valid = [int(r["command_valid"]) for r in rows]
    mode = [int(r["actuator_mode"]) for r in rows]
    force = [float(r["force_applied_n"]) for r in rows]
    command = [float(r["force_command_n"]) for r in rows]
    # The outage: the longest run of periods without a valid command.
    best, start, run_start = 0, None, None
    for k, v in enumerate(valid + [1]):
        if not v and run_start is None:
            run_start = k
        if v and run_start is not None:
            if k - run_start > best:
                best, start = k - run_start, run_start
            run_start = None
    check(best >= 200, f"the plant saw the outage: {best} periods without a command "
          f"(from sample {start})")
    if start is None:
        return
    hold_periods, safe_by = 5, 50 + 5  # safety.command_timeout_s, hold_s (+ a period or so)
    # Row k: the force acting at sample k; the last command (row start - 1) took effect on
    # arrival within its period, so it is the force from sample `start` on.
    last = command[start - 1]
    held = all(abs(force[k] - last) <= 1e-9 * max(1.0, abs(last))
               for k in range(start, start + hold_periods))
    check(held, f"the actuator held its last command ({last:.1f} N) when commands stopped")
    safe_at = next((k for k in range(start, min(len(mode), start + 400)) if mode[k] == SAFE), None)
    check(safe_at is not None and safe_at - start <= safe_by,
          f"the actuator went SAFE {None if safe_at is None else safe_at - start} ms into the "
          f"outage (bound: {safe_by} ms)")
    back = start + best
    active_again = next((k for k in range(back, len(mode)) if mode[k] == ACTIVE), None)
    check(active_again is not None and active_again - back <= 1000,
          f"ACTIVE again {None if active_again is None else active_again - back} ms after "
          f"commands came back (bound: 1000 ms)")
    check(mode[-1] == ACTIVE, "ACTIVE at the end of the run")
    to_safe = [t for t in s["supervisor"]["transitions"] if t["to"] == "SAFE"]
    to_active = [t for t in s["supervisor"]["transitions"] if t["to"] == "ACTIVE"]
    check(bool(to_safe) and bool(to_active) and to_active[-1]["t_s"] > to_safe[0]["t_s"],
          "the supervisor went SAFE and came back to ACTIVE "
          f"({[(t['t_s'], t['to']) for t in s['supervisor']['transitions']]})")
    check(s["controlled"]["stable"], "the loop stayed stable")


def amdtdc(*args):
    r = subprocess.run([AMDTDC, *args], capture_output=True, text=True)
    check(r.returncode == 0, f"amdtdc {' '.join(args)} ({r.stderr.strip()})")


def test_secure(site, out):
    # The site's keystore, and a rogue one: another CA that claims to be the controller.
    secure = secured_site(out, 39)
    keys, rogue_keys = os.path.join(out, "keys"), os.path.join(out, "rogue-keys")
    amdtdc("keys", "init", rogue_keys, "--org", "amdtdc")
    amdtdc("keys", "issue", rogue_keys, "--identity", "controller")
    # Forces no controller would ask for, to find in the plant's record if one got through.
    # The operators' identity (ctl) also tries to trip the actuator past the supervisor.
    rogues = {"no certificate": ("-", "controller", 12345.0),
              "self-signed controller": (rogue_keys, "controller", 23456.0),
              "the sensor's identity": (keys, "sensor", 34567.0),
              "the operators' identity": (keys, "ctl", 45678.0)}
    running = {}

    def start_rogues():
        time.sleep(1.0)
        for name, (store, identity, force) in rogues.items():
            running[name] = subprocess.Popen(
                ["ip", "netns", "exec", "amdtdc-control", ROGUE, secure, "control", store,
                 identity, "14", str(force)] + (["actuator"] if identity == "ctl" else []),
                stdout=subprocess.PIPE, text=True)

    codes, _ = launch_all(site, out, site_file=secure, during=start_rogues)
    s = common_checks(site, out, codes)
    results = {}
    for name, p in running.items():
        try:
            lines = p.communicate(timeout=30)[0].strip().splitlines()
            results[name] = json.loads(lines[-1] if lines else "")
        except (subprocess.TimeoutExpired, ValueError) as e:
            p.kill()
            check(False, f"rogue '{name}' reported ({e})")
    if s is None or len(results) != len(rogues):
        return
    loop = s["loop"]
    answered = 1 - loop["lost_commands"] / loop["samples"]
    # Under attack the loop keeps working, if slower: every rogue's announcements and failed
    # handshakes cost each secured participant CPU (docs/security.md, threat model).
    check(answered >= 0.99, f"the secured loop works under attack: {100 * answered:.3f} % answered "
          f"(p50 {loop['latency_us']['p50']:.0f} µs, {loop['late_commands']} late, "
          f"{loop['lost_commands']} lost)")
    # The rogues' handshakes can starve the loop long enough for the fail-safe (a SAFE from a
    # silent or lost service): it must then come back. No SAFE may stay.
    trans = s["supervisor"]["transitions"]
    stuck = [t for i, t in enumerate(trans) if t["to"] == "SAFE" and
             not any(u["to"] == "ACTIVE" for u in trans[i + 1:])]
    check(not stuck, f"every SAFE under attack recovered to ACTIVE "
          f"({sum(t['to'] == 'SAFE' for t in trans)} SAFE, not recovered: {stuck})")
    for name in ("no certificate", "self-signed controller"):
        r = results[name]
        check(r["outputs_received"] == 0, f"{name}: received no loop sample ({r})")
        check(r["commands_sent"] > 0 or not r["writer"],
              f"{name}: forged {r['commands_sent']} commands (blind)")
    r = results["the sensor's identity"]
    check(r["participant"] and r["outputs_received"] > 0,
          f"the sensor's identity joins and reads plant outputs, as it may ({r})")
    check(not r["writer"] and "amdtdc/command" in r["error"],
          f"the sensor's identity may not write amdtdc/command ({r['error']})")
    r = results["the operators' identity"]
    check(r["participant"] and not r["actuator_writer"] and "amdtdc/actuator" in r["error"],
          f"the operators' identity may not write amdtdc/actuator ({r['error']})")
    check(r["directive_writer"] and r["directives_sent"] > 0,
          f"the operators' identity sent {r['directives_sent']} SAFE actuator modes on "
          "amdtdc/directive, as it may write there")
    forged = {f for _, _, f in rogues.values()}
    rows = plant_record(site, out)
    applied = [row for row in rows
               if float(row["force_command_n"]) in forged or float(row["force_applied_n"]) in forged]
    check(not applied, f"no forged command reached the plant ({len(applied)} samples)")
    # A directed actuator mode (code "directive") carries the reason of the directive; the
    # supervisor's is the reason of its own transition to that mode. One that matches no
    # supervisor transition is a rogue's obeyed. (SAFE by itself under the rogues' CPU load,
    # code command_timeout, is the fail-safe's, and allowed.) Matched by text, not time: the
    # supervisor's clock of the loop runs ahead of the plant's under load.
    sup = s["supervisor"]["transitions"]
    directed = [t for t in s["actuator"]["transitions"] if t["code"] == "directive"]
    obeyed = [t for t in directed if not any(
        u["to"] == t["to"] and t["reason"].endswith(u["reason"]) for u in sup)]
    check(not obeyed, f"the actuator took modes from the supervisor only "
          f"({len(directed)} directed, {len(obeyed)} not by the supervisor: {obeyed[:2]})")
    refused = [e for e in s.get("events", []) if e.get("code") == "directive_refused"]
    check(refused, "the plant reported the actuator modes it refused (event directive_refused)")
    # The plant counts every command it receives, the controller every one it sends: a forged
    # command that reached the plant, applied or rejected, would make the plant's count the
    # larger (the rogues sent thousands each).
    counts = {p["name"]: p for p in s["processes"]}
    received, sent = counts["plant"]["samples_in"], counts["controller"]["samples_out"]
    check(received <= sent, f"the plant received {received} commands, the controller sent {sent}: "
          f"none from a rogue ({loop['rejected_commands']} rejected, each a late real one)")
    check(s["controlled"]["stable"], "the loop stayed stable")


def secured_site(out, domain, office=None):
    """A copy of the test site on `domain`, secured by a fresh keystore with every identity;
    `office`: the office host's services instead of the supervisor alone."""
    secure = os.path.join(out, "site.yaml")
    with open(SITE) as f:
        text = f.read().replace("domain: 37", f"domain: {domain}")
    if office:
        text = text.replace("services: [supervisor]", f"services: [{', '.join(office)}]")
    with open(secure, "w") as f:
        f.write(text + "security: {keystore: keys}\n")
    keys = os.path.join(out, "keys")
    amdtdc("keys", "init", keys)
    amdtdc("keys", "issue", keys, "--site", secure)
    return secure


class Booted:
    """systemd as the init of one host: its own pid, mount and UTS namespaces inside the host's
    network namespace, seeing only the units installed under `prefix`."""

    def __init__(self, host, prefix, log):
        self.host = host
        self.log = open(log, "w")
        self.proc = subprocess.Popen(
            ["ip", "netns", "exec", f"amdtdc-{host}", "unshare", "--pid", "--fork", "--mount",
             "--uts", "--mount-proc", BOOT, prefix], stdout=self.log, stderr=subprocess.STDOUT)
        self.init_pid = None

    def pid(self):
        """The pid of this host's systemd (seen from outside), once it runs."""
        if self.init_pid is None:
            r = subprocess.run(["pgrep", "-P", str(self.proc.pid)], capture_output=True, text=True)
            for child in r.stdout.split():  # unshare's fork: the namespace's init
                exe = os.path.realpath(f"/proc/{child}/exe") if os.path.exists(f"/proc/{child}") else ""
                if exe.endswith("/systemd"):
                    self.init_pid = int(child)
        return self.init_pid

    def systemctl(self, *args):
        return subprocess.run(["nsenter", "-t", str(self.pid()), "-m", "-p", "systemctl", *args],
                              capture_output=True, text=True)

    def show(self, unit):
        r = self.systemctl("show", unit, "-p", "ActiveState", "-p", "SubState", "-p",
                           "NRestarts", "-p", "StatusText", "-p", "Result", "-p", "MainPID")
        return dict(line.split("=", 1) for line in r.stdout.splitlines() if "=" in line)

    def stop(self):
        if self.pid():
            os.kill(self.pid(), 9)  # the namespace's init: the kernel ends all of its processes
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        self.log.close()


def ctl_status(site_file, host="office"):
    r = subprocess.run(["ip", "netns", "exec", f"amdtdc-{host}", AMDTDC, "ctl", "status",
                        "--site", site_file, "--host", host, "--json"],
                       capture_output=True, text=True)
    try:
        return json.loads(r.stdout) if r.returncode == 0 else None
    except ValueError:
        return None


def wait_until(predicate, timeout_s, every_s=0.5):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(every_s)
    return None


def healthz(address):
    """The installed dashboard's /healthz, read from the office host (no DDS handshake: each
    `amdtdc ctl` joining a secured site costs every participant a handshake's CPU)."""
    r = subprocess.run(["ip", "netns", "exec", "amdtdc-office", "curl", "-s", "--max-time", "3",
                        f"http://{address}:8080/healthz"], capture_output=True, text=True)
    try:
        return json.loads(r.stdout) if r.returncode == 0 else None
    except ValueError:
        return None


def loop_is_active(address, timeout_s=40):
    """Waits until the loop is under control: the supervisor ACTIVE or DEGRADED (control goes on,
    with an alarm: on a loaded 2-core host a secured loop's late commands make DEGRADED
    episodes common), as the dashboard sees it, with plant outputs fresh (the loop runs)."""
    seen = []

    def active():
        h = healthz(address)
        if h is None:
            seen.append(None)
            return None
        ages = h.get("topic_age_s", {})
        output_age = next((v for k, v in ages.items() if "plant_output" in k), None)
        seen.append({"supervisor_mode": h.get("supervisor_mode"), "plant_output_age_s": output_age})
        ok = h.get("supervisor_mode") in ("ACTIVE", "DEGRADED") and output_age is not None and \
            output_age < 0.5
        return h if ok else None
    result = wait_until(active, timeout_s, every_s=1.0)
    return result or {"failed": True, "seen": seen[-4:]}


def test_boot(site, out):
    if not os.path.exists(SYSTEMD) or shutil.which("systemd-analyze") is None:
        check(False, f"systemd is installed ({SYSTEMD}, systemd-analyze: deploy/setup.sh installs "
              "the systemd package)")
        return
    # The dashboard too: the test reads the loop's state from its /healthz. (Not the recorder:
    # eight secured participants are more than this 2-core host runs a 1 kHz loop beside.)
    secure = secured_site(out, 41, office=["supervisor", "dashboard"])
    site = json.loads(subprocess.run([AMDTDC, "site", "check", secure, "--json"],
                                     capture_output=True, text=True, check=True).stdout)
    units = {}
    for h in site["hosts"]:
        prefix = os.path.join(out, "root-" + h["name"])
        r = subprocess.run([AMDTDC, "site", "install", secure, "--host", h["name"], "--config",
                            SCENARIO, "--prefix", prefix], capture_output=True, text=True)
        check(r.returncode == 0, f"amdtdc site install --host {h['name']} ({r.stderr.strip()})")
        unit_dir = os.path.join(prefix, "etc", "systemd", "system")
        units[h["name"]] = sorted(os.listdir(unit_dir)) if os.path.isdir(unit_dir) else []
        # systemd's own parser: every key known, every value valid, every executable there.
        files = [os.path.join(unit_dir, u) for u in units[h["name"]]]
        v = subprocess.run(["systemd-analyze", "verify", *files], capture_output=True, text=True)
        check(v.returncode == 0 and not v.stderr.strip() and not v.stdout.strip(),
              f"systemd-analyze verify accepts host {h['name']}'s units {units[h['name']]} "
              f"({(v.stdout + v.stderr).strip()[:400]})")
        keys = os.path.join(prefix, "etc", "amdtdc", "keys")
        check(not os.path.exists(os.path.join(keys, "private")) and
              sorted(os.listdir(os.path.join(keys, "enclaves"))) ==
              sorted(h["services"] + [f"launcher-{h['name']}"] +
                     (["ctl"] if h["name"] == site["coordinator"] else [])),
              f"host {h['name']} got only its own identities, and no CA key")
    if failures:
        return
    booted = {}
    try:
        for h in site["hosts"]:
            booted[h["name"]] = Booted(h["name"], os.path.join(out, "root-" + h["name"]),
                                       os.path.join(out, h["name"] + "-boot.log"))

        def every_unit(state):
            for name, b in booted.items():
                for u in units[name]:
                    if u.endswith(".service") and b.show(u).get("ActiveState") != state:
                        return False
            return True

        up = wait_until(lambda: every_unit("active"), 60)
        states = {f"{n}/{u}": f"{b.show(u).get('ActiveState')} {b.show(u).get('StatusText')}"
                  for n, b in booted.items() for u in units[n] if u.endswith(".service")}
        check(up, f"every unit of every host is active: each said READY once matched ({states})")
        office_host = next(h for h in site["hosts"] if h["name"] == "office")
        address = office_host["address"]
        status = loop_is_active(address)
        check("failed" not in status,
              f"the coordinator started the loop: the actuator is under control ({status})")
        if "failed" in status:
            return
        # The operators' console from the office host, with its ctl identity.
        c = ctl_status(secure)
        check(c is not None and c["mode"] in ("ACTIVE", "DEGRADED") and
              {h["service"] for h in c["services"]} >= {"plant", "wind", "sensor", "controller"} and
              all(h["alive"] for h in c["services"]),
              f"amdtdc ctl status --site sees the loop under control and every service alive ({c})")
        page = subprocess.run(["ip", "netns", "exec", "amdtdc-office", "curl", "-s", "-o",
                               "/dev/null", "-w", "%{http_code}",
                               f"http://{office_host['address']}:8080/"],
                              capture_output=True, text=True)
        check(page.stdout == "200", f"the installed dashboard serves its page on office's "
              f"address (HTTP {page.stdout or page.stderr.strip()})")
        roof, control = booted["roof"], booted["control"]

        def restarted(b, unit, n):
            s = b.show(unit)
            return s if s.get("NRestarts") == str(n) and s.get("ActiveState") == "active" else None

        # A crash: systemd restarts the controller, which takes START and controls again.
        control.systemctl("kill", "-s", "KILL", "amdtdc-controller.service")
        s = wait_until(lambda: restarted(control, "amdtdc-controller.service", 1), 20)
        check(s, f"a killed controller is restarted by systemd ({control.show('amdtdc-controller.service')})")
        s = loop_is_active(address)
        check("failed" not in s, f"the loop is under control again after the controller's restart ({s})")
        # A hang: the sensor stops feeding its watchdog; systemd kills and restarts it.
        t_hang = time.monotonic()
        control.systemctl("kill", "-s", "STOP", "amdtdc-sensor.service")
        s = wait_until(lambda: restarted(control, "amdtdc-sensor.service", 1), 20)
        check(s and time.monotonic() - t_hang < 2 + 1 + 6,
              f"a hung sensor is restarted by its watchdog (WatchdogSec=2) within "
              f"{time.monotonic() - t_hang:.1f} s ({control.show('amdtdc-sensor.service')})")
        s = loop_is_active(address)
        check("failed" not in s, f"the loop is under control again after the sensor's restart ({s})")
        # The plant: it restarts at step 0, and its wind restarts with it.
        roof.systemctl("kill", "-s", "KILL", "amdtdc-plant.service")
        s = wait_until(lambda: restarted(roof, "amdtdc-plant.service", 1) and
                       restarted(roof, "amdtdc-wind.service", 1), 30)
        check(s, f"a killed plant is restarted, and its wind with it "
              f"({roof.show('amdtdc-plant.service')}, {roof.show('amdtdc-wind.service')})")
        s = loop_is_active(address)
        check("failed" not in s, f"the loop is under control again after the plant's restart ({s})")
    finally:
        for b in booted.values():
            b.stop()


def main(argv):
    if len(argv) != 2 or argv[1] not in ("loop", "link", "secure", "boot"):
        print(__doc__, file=sys.stderr)
        return 2
    if not os.path.exists(AMDTDC):
        print(f"site_test: {AMDTDC} not built", file=sys.stderr)
        return 1
    site = site_hosts()
    r = netns("up", SITE)
    if r.returncode == SKIP:
        print(f"site_test: skipped: {r.stderr.strip()}")
        return SKIP
    if r.returncode != 0:
        print(f"site_test: could not make the namespaces: {r.stderr.strip()}", file=sys.stderr)
        return 1
    out = tempfile.mkdtemp(prefix=f"amdtdc-site-{argv[1]}-")
    try:
        {"loop": test_loop, "link": test_link, "secure": test_secure,
         "boot": test_boot}[argv[1]](site, out)
    finally:
        netns("down", SITE)
    if failures:
        print(f"site_test {argv[1]}: {len(failures)} check(s) failed; output kept in {out}")
        return 1
    shutil.rmtree(out, ignore_errors=True)
    print(f"site_test {argv[1]}: every check passed")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
