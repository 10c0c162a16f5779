#!/usr/bin/env python3
"""The deployment files agree with the service they deploy.

docker/nginx.conf, docker/compose.yaml and deploy/kubernetes/*.yaml restate the service's
limits (body size, read timeouts, the drain, the memory budget) and name its flags' environment
variables. This test reads the defaults from the binary itself (`shadelab serve --help`, each
flag's "=DEFAULT (Env:NAME)") and holds every restated figure to them, so that a changed default
or a misspelt variable fails here instead of in a deployment. nginx itself checks the syntax of
docker/nginx.conf (`nginx -t`, with the compose service names pointed at loopback).

    deploy_files_test.py --shadelab build/ci/server/shadelab --source .
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

import yaml

UNITS = {"": 1, "k": 1 << 10, "m": 1 << 20, "g": 1 << 30}
KUBE_UNITS = {"Ki": 1 << 10, "Mi": 1 << 20, "Gi": 1 << 30, "M": 10**6, "G": 10**9, "": 1}

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def serve_defaults(shadelab):
    """{env name: default text} and {env name: flag} from `shadelab serve --help`."""
    text = subprocess.run([shadelab, "serve", "--help"], check=True, capture_output=True,
                          text=True).stdout
    defaults, flags = {}, {}
    for m in re.finditer(r"(--[a-z0-9-]+)[ ,][^\n]*?(?:=(\S+))? \(Env:(SHADELAB_[A-Z0-9_]+)\)", text):
        flags[m.group(3)] = m.group(1)
        defaults[m.group(3)] = m.group(2)
    if len(flags) < 20:
        sys.exit("could not read the flags of `shadelab serve --help`:\n" + text)
    return defaults, flags


def seconds(text):
    m = re.fullmatch(r"(\d+(?:\.\d+)?)(ms|s|m)?", str(text))
    value = float(m.group(1))
    return value / 1000 if m.group(2) == "ms" else value * 60 if m.group(2) == "m" else value


def nginx_directives(conf):
    """Every `name args;` of the file (comments dropped), as (name, [args])."""
    body = re.sub(r"#[^\n]*", "", conf)
    return [(d[0], d[1:]) for d in (s.split() for s in re.split(r"[;{}]", body)) if d]


def one(directives, name):
    found = [args for n, args in directives if n == name]
    check(len(found) == 1, f"nginx.conf has one `{name}`")
    return found[0] if found else [""]


def check_nginx(source, defaults, nginx):
    path = os.path.join(source, "docker", "nginx.conf")
    conf = open(path).read()
    d = nginx_directives(conf)
    size = re.fullmatch(r"(\d+)([kmg]?)", one(d, "client_max_body_size")[0].lower())
    check(size and int(size.group(1)) * UNITS[size.group(2)] == int(defaults["SHADELAB_BODY_LIMIT"]),
          "nginx client_max_body_size is the service's --body-limit")
    check(seconds(one(d, "client_header_timeout")[0]) == seconds(defaults["SHADELAB_HEADER_TIMEOUT"]),
          "nginx client_header_timeout is --header-timeout")
    check(seconds(one(d, "client_body_timeout")[0]) == seconds(defaults["SHADELAB_BODY_TIMEOUT"]),
          "nginx client_body_timeout is --body-timeout")
    check(seconds(one(d, "proxy_read_timeout")[0]) > seconds(defaults["SHADELAB_JOB_DEADLINE"]),
          "nginx waits for an answer longer than --job-deadline")
    upstream = re.search(r"upstream\s+\w+\s*\{(.*?)\}", re.sub(r"#[^\n]*", "", conf), re.S)
    pooled = nginx_directives(upstream.group(1)) if upstream else []
    idle = [args for n, args in pooled if n == "keepalive_timeout"]
    check(len(idle) == 1 and seconds(idle[0][0]) < seconds(defaults["SHADELAB_IDLE_TIMEOUT"]),
          "nginx drops an idle upstream connection before the service's --idle-timeout does")
    check(any(n == "least_conn" for n, _ in d), "nginx balances by least connections")
    servers = [args for n, args in pooled if n == "server"]
    check(len(servers) == 3 and all(any(a.startswith("max_fails=") for a in s) for s in servers),
          "nginx has three upstreams, each with a passive health check (max_fails)")
    check(any(n == "proxy_set_header" and args == ["Connection", '""'] for n, args in d) and
          one(d, "proxy_http_version") == ["1.1"] and any(n == "keepalive" for n, _ in pooled),
          "nginx keeps upstream connections alive (HTTP/1.1, no Connection header, a pool)")
    if nginx is None:
        check(False, "nginx is installed (scripts/install-deps.sh installs it)")
        return
    with tempfile.TemporaryDirectory() as tmp:
        # Compose's names resolve only inside compose: point them at loopback for the syntax check.
        local = re.sub(r"shadelab-\d:8080", "127.0.0.1:8080", conf)
        local = re.sub(r"resolver [^;]*;", "", local)
        open(os.path.join(tmp, "nginx.conf"), "w").write(local)
        os.makedirs(os.path.join(tmp, "logs"))
        r = subprocess.run([nginx, "-t", "-p", tmp, "-c", os.path.join(tmp, "nginx.conf"),
                            "-e", os.path.join(tmp, "logs", "error.log"),
                            "-g", "pid " + os.path.join(tmp, "nginx.pid") + ";"],
                           capture_output=True, text=True)
        check(r.returncode == 0, "nginx -t accepts docker/nginx.conf" +
              ("" if r.returncode == 0 else ": " + r.stderr.strip()))


def check_env(env, flags, where):
    for name in env:
        check(name in flags, f"{where}: {name} is a variable of `shadelab serve`")


def kube_bytes(text):
    m = re.fullmatch(r"(\d+)(Ki|Mi|Gi|M|G|)", str(text))
    return int(m.group(1)) * KUBE_UNITS[m.group(2)]


def check_compose(source, defaults, flags):
    doc = yaml.safe_load(open(os.path.join(source, "docker", "compose.yaml")))
    services = doc["services"]
    replicas = {n: s for n, s in services.items() if "SHADELAB_REDIS" in (s.get("environment") or {})}
    check(len(replicas) == 3, "compose runs three replicas on Redis")
    for name, s in replicas.items():
        check_env(s["environment"], flags, f"compose {name}")
        drain = seconds(s["environment"].get("SHADELAB_DRAIN_TIMEOUT", defaults["SHADELAB_DRAIN_TIMEOUT"]))
        check(seconds(s["stop_grace_period"]) > drain,
              f"compose {name}: stop_grace_period outlasts the drain ({drain:g} s)")
        limit = s["deploy"]["resources"]["limits"]["memory"]
        check(kube_bytes(limit) > int(defaults["SHADELAB_MEMORY_BUDGET"]),
              f"compose {name}: the memory limit {limit} is above --memory-budget")
    redis = " ".join(services["redis"]["command"])
    check("--appendonly yes" in redis, "compose's Redis keeps an append-only file")
    check("nginx" in services and "8080:8080" in services["nginx"]["ports"],
          "compose publishes nginx, not the replicas")


def check_kubernetes(source, defaults, flags):
    docs = []
    for f in sorted(os.listdir(os.path.join(source, "deploy", "kubernetes"))):
        if f.endswith(".yaml"):
            docs += [d for d in yaml.safe_load_all(open(os.path.join(source, "deploy", "kubernetes", f))) if d]
    by_kind = {}
    for d in docs:
        by_kind.setdefault(d["kind"], []).append(d)
    for kind in ("Deployment", "Service", "HorizontalPodAutoscaler", "PodDisruptionBudget", "StatefulSet"):
        check(kind in by_kind, f"kubernetes has a {kind}")
    dep = next(d for d in by_kind.get("Deployment", []) if d["metadata"]["name"] == "shadelab")
    pod = dep["spec"]["template"]["spec"]
    c = pod["containers"][0]
    env = {e["name"]: e.get("value") for e in c.get("env", [])}
    check_env(env, flags, "kubernetes Deployment")
    check(c["readinessProbe"]["httpGet"]["path"] == "/readyz", "readiness probe asks /readyz")
    check(c["livenessProbe"]["httpGet"]["path"] == "/healthz", "liveness probe asks /healthz")
    pre = " ".join(c["lifecycle"]["preStop"]["exec"]["command"])
    m = re.search(r"sleep (\d+)", pre)
    pre_stop = int(m.group(1)) if m else 0
    drain = seconds(env.get("SHADELAB_DRAIN_TIMEOUT") or defaults["SHADELAB_DRAIN_TIMEOUT"])
    check(pod["terminationGracePeriodSeconds"] > pre_stop + drain,
          f"the grace period outlasts preStop ({pre_stop} s) and the drain ({drain:g} s)")
    limit = kube_bytes(c["resources"]["limits"]["memory"])
    budget = int(env.get("SHADELAB_MEMORY_BUDGET") or defaults["SHADELAB_MEMORY_BUDGET"])
    check(limit > budget, "the pod's memory limit is above --memory-budget")
    check(kube_bytes(c["resources"]["requests"]["memory"]) <= limit, "memory request <= limit")
    pdb = by_kind["PodDisruptionBudget"][0]["spec"]
    hpa = by_kind["HorizontalPodAutoscaler"][0]["spec"]
    check(pdb["minAvailable"] < hpa["minReplicas"] <= hpa["maxReplicas"],
          "the PodDisruptionBudget lets a pod go while the autoscaler's minimum runs")
    redis = by_kind["StatefulSet"][0]["spec"]["template"]["spec"]["containers"][0]
    check("--appendonly yes" in " ".join(redis.get("args", [])), "Redis StatefulSet keeps an AOF")
    url = env.get("SHADELAB_REDIS", "")
    services = {d["metadata"]["name"] for d in by_kind["Service"]}
    check(re.match(r"redis://([^:/]+)", url) and re.match(r"redis://([^:/]+)", url).group(1) in services,
          "SHADELAB_REDIS names a Service of the same files")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--shadelab", required=True)
    ap.add_argument("--source", required=True)
    args = ap.parse_args()
    defaults, flags = serve_defaults(args.shadelab)
    nginx = shutil.which("nginx") or next((p for p in ("/usr/sbin/nginx",) if os.path.exists(p)), None)
    check_nginx(args.source, defaults, nginx)
    check_compose(args.source, defaults, flags)
    check_kubernetes(args.source, defaults, flags)
    if failures:
        sys.exit(f"{len(failures)} check(s) failed")
    print("deploy files: all checks passed")


if __name__ == "__main__":
    main()
