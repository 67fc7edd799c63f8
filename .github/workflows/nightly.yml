# The nightly validation job: every shipped vehicle (the zoo), reports kept as an artifact.
# One history file per vehicle: reports/history.<vehicle>.jsonl (harness/nightly/zoo.py).
name: nightly-crosscheck
on:
  schedule:
    - cron: "17 2 * * *"   # every night at 02:17 UTC
  workflow_dispatch: {}
jobs:
  crosscheck:
    runs-on: ubuntu-latest
    timeout-minutes: 120   # six vehicles, each a whole nightly run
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
