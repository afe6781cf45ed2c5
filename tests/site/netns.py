#!/usr/bin/env python3
"""One network namespace per host of a site file, on a bridge, with the site's addresses.

    tests/site/netns.py up SITE.yaml      make them (root); prints the namespaces
    tests/site/netns.py down SITE.yaml    remove them
    tests/site/netns.py exec SITE.yaml HOST -- CMD ...   run CMD in HOST's namespace
    tests/site/netns.py flap SITE.yaml HOST SECONDS      take HOST's link down for SECONDS

Namespace `amdtdc-HOST`, its interface eth0 (a veth pair whose other end `amdtdc-v-HOST`
joins the bridge `amdtdc-br`), the host's address /24 on it, loopback up. The site is read
with `amdtdc site check --json`, so the harness and the launchers agree on it.
Exit 0; 77 (skipped) where namespaces cannot be made (not root); 1 on failure.
"""
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
AMDTDC = os.environ.get("AMDTDC", os.path.join(ROOT, "build", "bin", "amdtdc"))
BRIDGE = "amdtdc-br"
SKIP = 77


def sh(*args, check=True):
    return subprocess.run(args, check=check, capture_output=True, text=True)


def load(site):
    out = subprocess.run([AMDTDC, "site", "check", site, "--json"], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"netns: {out.stderr.strip()}")
    return json.loads(out.stdout)


def ns(host):
    return f"amdtdc-{host}"


def can_make_namespaces():
    if os.geteuid() != 0:
        return "not root: network namespaces need root (CI runs as root)"
    probe = sh("ip", "netns", "add", "amdtdc-probe", check=False)
    if probe.returncode != 0:
        return f"cannot make a network namespace here: {probe.stderr.strip()}"
    sh("ip", "netns", "del", "amdtdc-probe", check=False)
    return None


def down(site):
    for h in site["hosts"]:
        sh("ip", "netns", "del", ns(h["name"]), check=False)
        sh("ip", "link", "del", f"amdtdc-v-{h['name']}", check=False)
    sh("ip", "link", "del", BRIDGE, check=False)


def up(site):
    down(site)
    sh("ip", "link", "add", BRIDGE, "type", "bridge")
    sh("ip", "link", "set", BRIDGE, "up")
    for h in site["hosts"]:
        n, veth = ns(h["name"]), f"amdtdc-v-{h['name']}"[:15]
        sh("ip", "netns", "add", n)
        sh("ip", "link", "add", veth, "type", "veth", "peer", "name", "eth0", "netns", n)
        sh("ip", "link", "set", veth, "master", BRIDGE, "up")
        sh("ip", "-n", n, "addr", "add", f"{h['address']}/24", "dev", "eth0")
        sh("ip", "-n", n, "link", "set", "eth0", "up")
        sh("ip", "-n", n, "link", "set", "lo", "up")
    # The bridge must not filter: some hosts load br_netfilter, which would put the namespaces'
    # traffic through the host's firewall.
    for f in ("bridge-nf-call-iptables", "bridge-nf-call-ip6tables"):
        p = f"/proc/sys/net/bridge/{f}"
        if os.path.exists(p):
            with open(p, "w") as fh:
                fh.write("0")


def flap(site, host, seconds):
    sh("ip", "-n", ns(host), "link", "set", "eth0", "down")
    time.sleep(seconds)
    sh("ip", "-n", ns(host), "link", "set", "eth0", "up")


def main(argv):
    if len(argv) < 3 or argv[1] not in ("up", "down", "exec", "flap"):
        print(__doc__, file=sys.stderr)
        return 2
    site = load(argv[2])
    if argv[1] in ("up", "exec", "flap"):
        why = can_make_namespaces()
        if why:
            print(f"netns: skipped: {why}", file=sys.stderr)
            return SKIP
    if argv[1] == "up":
        up(site)
        print(" ".join(ns(h["name"]) for h in site["hosts"]))
    elif argv[1] == "down":
        down(site)
    elif argv[1] == "flap":
        flap(site, argv[3], float(argv[4]))
    else:
        host, cmd = argv[3], argv[argv.index("--") + 1:]
        os.execvp("ip", ["ip", "netns", "exec", ns(host), *cmd])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
