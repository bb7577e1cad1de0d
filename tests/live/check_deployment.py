#!/usr/bin/env python3
"""The deployment files agree with each other and with the binaries.

docker-compose.yml, the Dockerfile, configs/compose.toml and
configs/vrc-slave.service name the same services, ports, paths and flags, and
the runtime image installs every library the binaries link. No Docker engine
runs where vrc is developed, so this reads the files (and asks Debian's
docker-compose to accept the compose file) instead of starting containers.

usage: check_deployment.py SOURCE_DIR BUILD_DIR VRC_MASTER VRC_SLAVE VRC
Prints one line per disagreement and exits 1 if there is any.
"""
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import tomllib

import yaml

# What debian:12-slim already holds of the libraries our binaries link.
BASE_IMAGE_PACKAGES = {"libc6", "libgcc-s1", "libstdc++6"}

problems = []


def problem(text):
    problems.append(text)


def parse_endpoint(endpoint, where):
    m = re.fullmatch(r"tcp://([^:/]+):(\d+)", endpoint)
    if not m:
        problem(f"{where}: endpoint {endpoint!r} is not tcp://HOST:PORT")
        return None, None
    return m.group(1), int(m.group(2))


def option(command, flag):
    """The value after `flag` in an argument list, or None."""
    return command[command.index(flag) + 1] if flag in command and command.index(flag) + 1 < len(command) else None


def compose_services(src):
    """The compose file as docker-compose resolves it (anchors merged, paths absolute)."""
    exe = shutil.which("docker-compose")
    if not exe:
        problem("docker-compose is not installed (scripts/install-deps installs Debian's)")
        with open(os.path.join(src, "docker-compose.yml")) as f:
            return yaml.safe_load(f)["services"]
    r = subprocess.run([exe, "-f", os.path.join(src, "docker-compose.yml"), "config"], capture_output=True, text=True)
    if r.returncode != 0:
        problem(f"docker-compose config refuses docker-compose.yml: {r.stderr.strip()}")
        return {}
    return yaml.safe_load(r.stdout)["services"]


def dockerfile_stages(src):
    """Per stage: its instructions as (KEYWORD, argument text), continuation lines joined."""
    text = open(os.path.join(src, "Dockerfile")).read().replace("\\\n", " ")
    stages = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        keyword, _, rest = line.partition(" ")
        if keyword.upper() == "FROM":
            stages.append([])
        if stages:
            stages[-1].append((keyword.upper(), rest.strip()))
    return stages


def mount(service, target):
    """The host folder mounted at `target` in a resolved compose service, and whether read-only."""
    for v in service.get("volumes", []):
        if isinstance(v, str):
            parts = v.split(":")
            v = {"source": parts[0], "target": parts[1], "read_only": len(parts) > 2 and parts[2] == "ro"}
        if v.get("target") == target:
            return v.get("source"), bool(v.get("read_only"))
    return None, False


def ports(service):
    """Published ports as dicts (host_ip, published, target), from long or short syntax."""
    out = []
    for p in service.get("ports", []):
        if isinstance(p, dict):
            out.append({"host_ip": p.get("host_ip", "0.0.0.0"), "published": int(p["published"]),
                        "target": int(p["target"])})
            continue
        parts = str(p).split("/")[0].split(":")
        host_ip = parts[0] if len(parts) == 3 else "0.0.0.0"
        out.append({"host_ip": host_ip, "published": int(parts[-2] if len(parts) > 1 else parts[-1]),
                    "target": int(parts[-1])})
    return out


def packages_of(library_paths):
    """The Debian package that ships each shared library (usrmerge: /lib and /usr/lib are one), in one dpkg call."""
    candidates = {}
    for path in library_paths:
        for p in {path, os.path.realpath(path)}:
            for c in (p, p[4:] if p.startswith("/usr/") else "/usr" + p):
                candidates[c] = path
    r = subprocess.run(["dpkg", "-S", *sorted(candidates)], capture_output=True, text=True)
    found = {}
    for line in r.stdout.splitlines():
        pkg, _, shipped = line.partition(": ")
        if shipped in candidates:
            found[candidates[shipped]] = pkg.split(":")[0]
    return found


def linked_libraries(binary):
    """NEEDED sonames of a binary, with the paths the loader finds them at."""
    r = subprocess.run(["ldd", binary], capture_output=True, text=True, check=True)
    needed = set(re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]",
                            subprocess.run(["readelf", "-d", binary], capture_output=True, text=True).stdout))
    found = {}
    for line in r.stdout.splitlines():
        m = re.match(r"\s*(\S+) => (\S+)", line)
        if m and m.group(1) in needed:
            found[m.group(1)] = m.group(2)
    for soname in needed - set(found):
        problem(f"{binary}: the loader does not find {soname}")
    return found


def main():
    src, build, master_bin, slave_bin, vrc_bin = sys.argv[1:6]
    services = compose_services(src)
    with open(os.path.join(src, "configs", "compose.toml"), "rb") as f:
        config = tomllib.load(f)
    stages = dockerfile_stages(src)
    runtime = stages[-1] if stages else []

    # --- the compose services run the config the image and the mounts provide ---
    master = services.get("master")
    if not master:
        problem("docker-compose.yml has no service 'master'")
        return
    config_path = option(master.get("command", []), "--config")
    configs_dir, _ = mount(master, os.path.dirname(config_path or ""))
    if not config_path or os.path.basename(config_path) != "compose.toml":
        problem(f"the master service runs with --config {config_path!r}, not .../compose.toml")
    elif not configs_dir or os.path.realpath(configs_dir) != os.path.realpath(os.path.join(src, "configs")):
        problem(f"{os.path.dirname(config_path)} in the master's container is not ./configs mounted ({configs_dir})")

    # The master: reachable by its service name, on the port it publishes.
    host, port = parse_endpoint(config["master"]["endpoint"], "compose.toml master.endpoint")
    if host is not None and host != "master":
        problem(f"compose.toml master.endpoint host {host!r} is not the service name 'master'")
    published = [p for p in ports(master) if p["target"] == port] if port else []
    if not published:
        problem(f"the master service does not publish its port {port} (ports: {master.get('ports')})")
    master_cmd = master.get("command", [])
    if not master_cmd or master_cmd[0] != "vrc-master":
        problem(f"the master service runs {master_cmd[:1]}, not vrc-master")

    # The slaves: a scalable service whose copies take their names from their
    # host names, or one service per [[slaves]] entry, named alike, reachable by that name.
    listed = {s["name"]: s["endpoint"] for s in config.get("slaves", [])}
    slave_services = {n: s for n, s in services.items() if s.get("command", [""])[0] == "vrc-slave"}
    if not slave_services:
        problem("docker-compose.yml runs no vrc-slave service")
    for name, svc in slave_services.items():
        cmd = svc["command"]
        if option(cmd, "--config") != config_path:
            problem(f"service {name!r} reads {option(cmd, '--config')!r}, the master {config_path!r}")
        if "--name-from-host" in cmd:
            if option(cmd, "--name") or option(cmd, "--endpoint"):
                problem(f"service {name!r} takes its name from its host name but also gives --name or --endpoint")
            continue
        given = option(cmd, "--name")
        if given != name:
            problem(f"service {name!r} runs vrc-slave --name {given!r}: the config lists slaves by service name")
        if name not in listed:
            problem(f"service {name!r} is not a [[slaves]] entry of compose.toml, so it has no endpoint")
    for name, endpoint in listed.items():
        h, _ = parse_endpoint(endpoint, f"compose.toml slave {name!r}")
        if name not in slave_services:
            problem(f"compose.toml lists slave {name!r} but no service runs it")
        elif h != name:
            problem(f"compose.toml slave {name!r} endpoint host {h!r} is not its service name")

    # The data root: ./data, read-only, where the config and the image say.
    root = config["master"]["data_root"]
    data_dir, read_only = mount(master, root)
    if not data_dir or os.path.realpath(data_dir) != os.path.realpath(os.path.join(src, "data")):
        problem(f"the master's data root {root} is not ./data mounted ({data_dir})")
    elif not read_only:
        problem(f"./data is mounted at {root} writable; the master only reads it")
    env = dict(kv.split("=", 1) for k, a in runtime if k == "ENV" for kv in shlex.split(a) if "=" in kv)
    if env.get("VRC_DATA_ROOT", root) != root:
        problem(f"the Dockerfile sets VRC_DATA_ROOT={env['VRC_DATA_ROOT']}, which overrides data_root = {root}")
    if not any(k == "VOLUME" and root in a.split() for k, a in runtime):
        problem(f"the Dockerfile declares no VOLUME {root}")

    # --- the image holds the binaries the services run, built where scripts/build puts them ---
    copied = {}
    for k, a in runtime:
        if k == "COPY" and a.startswith("--from=build"):
            *sources, dest = a.split()[1:]
            for s in sources:
                copied[os.path.basename(s)] = (s, dest)
    for binary in (master_bin, slave_bin, vrc_bin):
        name = os.path.basename(binary)
        if name not in copied:
            problem(f"the Dockerfile's runtime stage does not copy {name}")
            continue
        source, dest = copied[name]
        expected = os.path.relpath(binary, build)
        if not source.endswith("/build/" + expected):
            problem(f"the Dockerfile copies {source}, but the build puts {name} at build/{expected}")
        if dest.rstrip("/") != "/usr/local/bin":
            problem(f"the Dockerfile copies {name} to {dest}, which is not on PATH as /usr/local/bin")
    for name, svc in services.items():
        exe = svc.get("command", [""])[0]
        if exe not in copied:
            problem(f"service {name!r} runs {exe!r}, which the image does not hold")
    cmd = next((a for k, a in runtime if k == "CMD"), "[]")
    if "/etc/vrc/compose.toml" in cmd and not any(k == "COPY" and a.split()[:2] == ["configs/", "/etc/vrc/"]
                                                  for k, a in runtime):
        problem("the Dockerfile's CMD reads /etc/vrc/compose.toml but does not COPY configs/ /etc/vrc/")

    # --- the runtime stage installs every library the binaries link ---
    installs = " ".join(a for k, a in runtime if k == "RUN")
    m = re.search(r"apt-get install (.*?)(?:&&|$)", installs)
    packages = {w for w in (m.group(1).split() if m else []) if not w.startswith("-")}
    linked = {binary: linked_libraries(binary) for binary in (master_bin, slave_bin, vrc_bin)}
    shipped_by = packages_of({path for libs in linked.values() for path in libs.values()})
    for binary, libs in linked.items():
        for soname, path in sorted(libs.items()):
            pkg = shipped_by.get(path)
            if pkg is None:
                problem(f"{os.path.basename(binary)} links {soname} ({path}), which no Debian package ships")
            elif pkg not in packages and pkg not in BASE_IMAGE_PACKAGES:
                problem(f"{os.path.basename(binary)} links {soname} from {pkg}, which the runtime stage does not install")

    # --- the workstation unit starts the slave as it can be started ---
    unit_path = os.path.join(src, "configs", "vrc-slave.service")
    unit = open(unit_path).read()
    exec_start = shlex.split(re.search(r"^ExecStart=(.*)$", unit, re.M).group(1))
    if exec_start[0] != "/usr/local/bin/vrc-slave":
        problem(f"vrc-slave.service runs {exec_start[0]}, not /usr/local/bin/vrc-slave (where the README installs it)")
    help_text = subprocess.run([slave_bin, "--help"], capture_output=True, text=True).stdout
    for flag in (a for a in exec_start[1:] if a.startswith("--")):
        if flag not in help_text:
            problem(f"vrc-slave.service passes {flag}, which vrc-slave --help does not list")
    for var in re.findall(r"^Environment=(\w+)=", unit, re.M):
        if var not in help_text:
            problem(f"vrc-slave.service sets {var}, which vrc-slave --help does not name")
    if option(exec_start, "--config") is None and "--master" not in exec_start and "VRC_MASTER_ENDPOINT" not in unit:
        problem("vrc-slave.service names no master: neither --master, --config nor VRC_MASTER_ENDPOINT")
    analyze = shutil.which("systemd-analyze")
    if not analyze:
        problem("systemd-analyze is not installed (scripts/install-deps installs systemd)")
    else:
        with tempfile.TemporaryDirectory() as tmp:
            # The binary is not installed here: verify the unit as it would run the built one.
            copy = os.path.join(tmp, "vrc-slave.service")
            with open(copy, "w") as f:
                f.write(unit.replace(exec_start[0], os.path.abspath(slave_bin)))
            r = subprocess.run([analyze, "verify", copy], capture_output=True, text=True)
            complaints = [l for l in (r.stdout + r.stderr).splitlines() if l.strip()]
            if r.returncode != 0 or complaints:
                problem("systemd-analyze verify vrc-slave.service: " + " | ".join(complaints or ["failed"]))

    # --- the README says what the compose file does ---
    readme = open(os.path.join(src, "README.md")).read()
    for p in published:
        address = f"{p['host_ip']}:{p['published']}"
        if address not in readme:
            problem(f"the README does not say the master is published on {address}")


if __name__ == "__main__":
    main()
    for p in problems:
        print("deployment: " + p)
    print(f"deployment: {len(problems)} disagreement(s)" if problems else "deployment: the files agree")
    sys.exit(1 if problems else 0)
