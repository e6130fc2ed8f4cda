#!/usr/bin/env python3
"""A skillbus skill-library client in Python: list the skills, then ask which apply at a state.

Uses only the PyPI packages `eclipse-zenoh` (1.10, matching the Rust side) and `cbor2`:

    python3 -m venv .venv && .venv/bin/pip install -r examples/python/requirements.txt
    .venv/bin/python examples/python/library_client.py --env pinball --state 0.5,0.5,0,0

Payloads are CBOR; the Zenoh encoding names the schema, `application/cbor;skillbus.<Type>/v<N>`.
Keys are `skillbus/{namespace}/library/...`; query parameters use Zenoh selector syntax
(`key?a=1;b=2`). Every store (replica) answers; the latest version of each skill wins.
"""

import argparse
import json
import sys
import time

import cbor2
import zenoh


def open_session(connect):
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("connect/endpoints", json.dumps(connect))
    conf.insert_json5("listen/endpoints", json.dumps(["tcp/127.0.0.1:0"]))
    return zenoh.open(conf)


def ask(session, selector, schema, timeout):
    """Queries every store; returns the decoded answers and the error messages."""
    answers, errors = [], []
    replies = session.get(
        selector,
        target=zenoh.QueryTarget.ALL,
        consolidation=zenoh.ConsolidationMode.NONE,
        timeout=timeout,
    )
    for reply in replies:
        if reply.ok is not None:
            encoding = str(reply.ok.encoding)
            if encoding != f"application/cbor;{schema}":
                errors.append(f"unexpected encoding {encoding}")
                continue
            answers.append(cbor2.loads(reply.ok.payload.to_bytes()))
        else:
            errors.append(reply.err.payload.to_string())
    return answers, errors


def ask_until_answered(session, selector, schema, deadline):
    """Retries until a store answers (a fresh peer needs a moment to meet the others)."""
    while True:
        answers, errors = ask(session, selector, schema, timeout=5.0)
        if answers:
            return answers
        if errors or time.monotonic() > deadline:
            sys.exit(f"{selector}: {'; '.join(errors) or 'no skill library answered'}")
        time.sleep(0.2)


def list_skills(session, prefix, deadline):
    """Every active skill, latest version, following the pages' cursors."""
    latest, after = {}, None
    while True:
        selector = f"{prefix}/skills?limit=500" + (f";after={after}" if after else "")
        pages = ask_until_answered(session, selector, "skillbus.SkillPage/v1", deadline)
        for page in pages:
            for record in page["skills"]:
                skill = record["skill"]
                if skill["id"] not in latest or latest[skill["id"]]["version"] < skill["version"]:
                    latest[skill["id"]] = skill
        after = next((p["next"] for p in pages if p["next"]), None)
        if after is None:
            return [latest[k] for k in sorted(latest)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--connect", action="append", help="Zenoh endpoint (default tcp/127.0.0.1:7447)")
    ap.add_argument("--namespace", default="default")
    ap.add_argument("--env", default="pinball")
    ap.add_argument("--state", required=True, help="comma-separated state, e.g. 0.5,0.5,0,0")
    ap.add_argument("--timeout", type=float, default=10.0, help="seconds to wait for a store")
    args = ap.parse_args()

    deadline = time.monotonic() + args.timeout
    session = open_session(args.connect or ["tcp/127.0.0.1:7447"])
    prefix = f"skillbus/{args.namespace}/library"
    try:
        for s in list_skills(session, prefix, deadline):
            tags = ",".join(s["tags"]) or "-"
            print(
                f"skill {s['id']} v{s['version']} env={s['env']} "
                f"abstraction={s['abstraction']['name']} parent={s['parent'] or '-'} tags={tags}"
            )
        selector = f"{prefix}/applicable/{args.env}?state={args.state};limit=20"
        lists = ask_until_answered(session, selector, "skillbus.ApplicableList/v1", deadline)
        best = {}
        for lst in lists:
            for a in lst["skills"]:
                s = a["record"]["skill"]
                if s["id"] not in best or best[s["id"]][0]["version"] < s["version"]:
                    best[s["id"]] = (s, a["score"])
        for s, score in sorted(best.values(), key=lambda x: (-x[1], x[0]["id"])):
            print(f"applicable {s['id']} v{s['version']} score={score:.4f}")
    finally:
        session.close()


if __name__ == "__main__":
    main()
