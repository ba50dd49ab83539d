"""Structure of the Kubernetes manifests and the container recipe in deploy/ (they cannot
run on the machines that test graspbench: no cluster, no container runtime). Checks what a
cluster would otherwise reject or silently get wrong: the Indexed Job hands each pod's
JOB_COMPLETION_INDEX to --shard, the shard count agrees everywhere, every shard folder is on
the one shared claim, and the merge reads exactly the shards the Job writes."""

import re
import shlex
from pathlib import Path

import yaml

DEPLOY = Path(__file__).resolve().parent.parent


def load(name):
    with open(DEPLOY / "k8s" / name) as f:
        docs = [d for d in yaml.safe_load_all(f) if d is not None]
    assert len(docs) == 1, f"{name}: one document"
    return docs[0]


def pod(job):
    spec = job["spec"]["template"]["spec"]
    assert len(spec["containers"]) == 1
    return spec, spec["containers"][0]


def claims(spec):
    return {v["name"]: v["persistentVolumeClaim"]["claimName"] for v in spec["volumes"] if "persistentVolumeClaim" in v}


def env(container):
    return {e["name"]: e["value"] for e in container.get("env", [])}


def test_the_claim_is_shared_by_every_node():
    pvc = load("pvc.yaml")
    assert (pvc["apiVersion"], pvc["kind"]) == ("v1", "PersistentVolumeClaim")
    assert pvc["spec"]["accessModes"] == ["ReadWriteMany"], "pods on several nodes write shard folders"
    assert re.fullmatch(r"\d+[MG]i", pvc["spec"]["resources"]["requests"]["storage"])


def test_the_indexed_job_runs_shard_i_of_n_into_the_shared_claim():
    job = load("shards-job.yaml")
    assert (job["apiVersion"], job["kind"]) == ("batch/v1", "Job")
    spec = job["spec"]
    assert spec["completionMode"] == "Indexed"
    n = spec["completions"]
    assert n >= 1 and spec["parallelism"] <= n
    pod_spec, container = pod(job)
    assert pod_spec["restartPolicy"] in ("OnFailure", "Never")
    variables = env(container)
    assert int(variables["SHARD_COUNT"]) == n, "the shard count in the command is the Job's completions"
    command = " ".join(container["command"] + container["args"])
    assert '--shard "$JOB_COMPLETION_INDEX/$SHARD_COUNT"' in command
    assert "--resume" in command, "a restarted pod resumes its shard"
    assert '--out "/shards/$JOB_COMPLETION_INDEX"' in command
    assert variables["STUDY"].split()[0] in ("paper", "bench", "crosscheck")
    mounts = {m["name"]: m["mountPath"] for m in container["volumeMounts"]}
    assert mounts["shards"] == "/shards"
    assert claims(pod_spec)["shards"] == load("pvc.yaml")["metadata"]["name"]


def test_the_merge_job_reads_every_shard_the_indexed_job_writes():
    shards = load("shards-job.yaml")
    n = shards["spec"]["completions"]
    job = load("merge-job.yaml")
    assert (job["apiVersion"], job["kind"]) == ("batch/v1", "Job")
    assert "completionMode" not in job["spec"], "one pod merges"
    pod_spec, container = pod(job)
    argv = container["command"]
    assert argv[:2] == ["graspbench", "merge"]
    out = argv.index("--out")
    assert argv[2:out] == [f"/shards/{i}" for i in range(n)]
    assert argv[out + 1].startswith("/shards/") and argv[out + 1] not in argv[2:out]
    assert claims(pod_spec)["shards"] == load("pvc.yaml")["metadata"]["name"]
    assert {m["mountPath"] for m in container["volumeMounts"]} == {"/shards"}
    assert pod(shards)[1]["image"] == container["image"], "shards and merge run one build (merge checks the commit)"


def test_the_image_is_built_in_two_stages_and_keeps_only_the_binary():
    lines = [l.strip() for l in (DEPLOY / "Dockerfile").read_text().splitlines() if l.strip() and not l.startswith("#")]
    stages = [l for l in lines if l.upper().startswith("FROM ")]
    assert len(stages) == 2 and " AS build" in stages[0], stages
    build = lines[lines.index(stages[0]) : lines.index(stages[1])]
    assert any("cargo build --release --locked" in l for l in build)
    final = lines[lines.index(stages[1]) :]
    copies = [shlex.split(l) for l in final if l.upper().startswith("COPY ")]
    assert copies == [["COPY", "--from=build", "/src/target/release/graspbench", "/usr/local/bin/graspbench"]]
    assert not any("cargo" in l for l in final), "no toolchain in the final image"
