# The nightly validation job: every shipped vehicle (the zoo), reports kept as an artifact.
# One history file per vehicle: reports/history.<vehicle>.jsonl (harness/nightly/zoo.py).
name: nightly-crosscheck
on:
  schedule:
    - cron: "17 2 * * *"   # every night at 02:17 UTC
  workflow_dispatch: {}
jobs:
  # The zoo on the lock: what CI passed with.
  crosscheck:
    runs-on: ubuntu-latest
    timeout-minutes: 75    # the zoo (about 8 min) + the full sensitivity study (no bisection, 20 seeds, the frequency column: 7 min without the seeds under load) + ~3 min of install, 2-core machine, 2026-12-23 (README): about 2x
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Restore the history of earlier runs
        uses: actions/cache/restore@v4
        with:
          path: reports/history*.jsonl
          key: crosscheck-history-${{ github.run_id }}
          restore-keys: crosscheck-history-
      - name: Nightly cross-check of the zoo (every shipped vehicle in every engine)
        run: python3 -m venv .venv && .venv/bin/pip install -q -c constraints.txt -e '.[test]' && .venv/bin/crosscheck run --vehicle all --history reports/history.jsonl
      - name: Detection power (fault catalogue; exits 1 while a detection target is missed)
        if: always()
        run: .venv/bin/crosscheck sensitivity --no-bisection --format text > reports/sensitivity.md
      - name: Save the history
        if: always()
        uses: actions/cache/save@v4
        with:
          path: reports/history*.jsonl
          key: crosscheck-history-${{ github.run_id }}
      - name: Keep the reports
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: crosscheck-reports
          path: reports/

  # The engines as they ship: each engine's newest release on the index against the lock's,
  # the same cross-check in both (crosscheck versions). A metric that moves beyond its
  # tolerance, or a newest release that fails to install, import or build, fails this job,
  # so a new engine release that changes a result is seen the next morning. CI (.ci/run)
  # never asks the index for new releases: it stays green on the day one appears.
  newest-releases:
    runs-on: ubuntu-latest
    timeout-minutes: 60   # three engines, two releases each (environments cached by uv)
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Restore the engines' environments and uv's wheel cache
        uses: actions/cache/restore@v4
        with:
          path: |
            ~/.cache/uv
            ~/.cache/crosscheck/envs
          key: crosscheck-envs-${{ hashFiles('constraints.txt', 'pyproject.toml') }}-${{ github.run_id }}
          restore-keys: crosscheck-envs-${{ hashFiles('constraints.txt', 'pyproject.toml') }}-
      - name: Install on the lock
        run: python3 -m venv .venv && .venv/bin/pip install -q -c constraints.txt -e '.[test]'
      - name: The newest release of each engine against the lock's
        run: |
          status=0
          for engine in mujoco exudyn drake; do
            .venv/bin/crosscheck versions --engine "$engine" --releases lock newest \
              --out "reports/versions-$engine" || status=1
          done
          exit $status
      - name: Save the environments
        if: always()
        uses: actions/cache/save@v4
        with:
          path: |
            ~/.cache/uv
            ~/.cache/crosscheck/envs
          key: crosscheck-envs-${{ hashFiles('constraints.txt', 'pyproject.toml') }}-${{ github.run_id }}
      - name: Keep the version reports
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: crosscheck-version-reports
          path: reports/versions-*/
