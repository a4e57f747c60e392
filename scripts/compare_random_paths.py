#!/usr/bin/env python3
"""Runs `pathplan` on random paths: trust region vs MAP and DAPA (paper settings).

Usage: scripts/compare_random_paths.py [--pathplan build/apps/pathplan/pathplan]
                                       [--segments 100] [--seeds 1-20]
Prints a Markdown table (one row per seed) and a summary: whether the trust
region reached a KKT point (status "converged") and its ET ratio to the best
of MAP and DAPA (< 1 means the trust region's schedule is faster).
"""
import argparse, json, os, subprocess, sys, tempfile

def run(pathplan, path, algo, out):
    cmd = [pathplan, "solve", path, "--quiet", "--algorithm", algo, "--output", out,
           "--time-limit", "60"]
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(out) as f:
        return json.load(f)

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pathplan", default="build/apps/pathplan/pathplan")
    ap.add_argument("--segments", type=int, default=100)
    ap.add_argument("--seeds", default="1-20")
    a = ap.parse_args()
    lo, hi = (int(x) for x in a.seeds.split("-"))
    tmp = tempfile.mkdtemp()
    rows, kkt_ok, ratios = [], 0, []
    for seed in range(lo, hi + 1):
        path = os.path.join(tmp, f"p{seed}.json")
        subprocess.run([a.pathplan, "generate", "--segments", str(a.segments), "--seed", str(seed),
                        "--output", path], check=True)
        r = {algo: run(a.pathplan, path, algo, os.path.join(tmp, f"r{seed}-{algo}.json"))
             for algo in ("trust-region", "map", "dapa")}
        tr = r["trust-region"]
        best_fp = min(x["total_time"] for k, x in r.items() if k != "trust-region"
                      and x["feasible"] and x["total_time"] is not None)
        ratio = tr["total_time"] / best_fp
        ratios.append(ratio)
        kkt_ok += tr["status"] == "converged"
        rows.append((seed, tr["status"], tr["total_time"], tr["kkt"]["stationarity"],
                     r["map"]["total_time"], r["dapa"]["total_time"], ratio,
                     tr["solve_seconds"], r["map"]["solve_seconds"], r["dapa"]["solve_seconds"]))
    print(f"| seed | TR status | TR ET | TR stationarity | MAP ET | DAPA ET | TR / best(MAP, DAPA) | TR s | MAP s | DAPA s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for row in rows:
        print("| %d | %s | %.4f | %.1e | %.4f | %.4f | %.4f | %.3f | %.3f | %.3f |" % row)
    print()
    print(f"trust region converged (KKT) on {kkt_ok} of {len(rows)} paths; "
          f"ET ratio to the best of MAP and DAPA: min {min(ratios):.4f}, "
          f"median {sorted(ratios)[len(ratios)//2]:.4f}, max {max(ratios):.4f}")

if __name__ == "__main__":
    sys.exit(main())
