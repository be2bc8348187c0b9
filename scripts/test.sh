#!/usr/bin/env bash
# The one test command: builds what it needs, then runs every test suite and sums them up.
#   Python: the training package's pytest suite (arguments to this script go to pytest), ruff
#           and import-linter, in the environment of scripts/python-env.sh.
#   Web:    production build, typecheck, layer rules (dependency-cruiser), eslint, vitest,
#           Playwright end-to-end tests in Debian's Chromium (installed with apt when missing).
# Every suite runs even if an earlier one failed; the last line is "N passed, N failed" and the
# exit status is non-zero if anything failed.
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
reports="$root/test-results/junit"
rm -rf "$reports"
mkdir -p "$reports"

# One pass/fail check that is not a test framework (typecheck, build) as a JUnit file.
check() {
  local name=$1; shift
  local started=$SECONDS
  if "$@"; then
    printf '<testsuite name="%s"><testcase name="%s" time="%s"/></testsuite>\n' "$name" "$name" $((SECONDS - started)) > "$reports/$name.xml"
  else
    printf '<testsuite name="%s"><testcase name="%s"><failure message="failed"/></testcase></testsuite>\n' "$name" "$name" > "$reports/$name.xml"
    return 1
  fi
}

echo "== python (pytest)"
if venv=$(bash scripts/python-env.sh); then
  "$venv/bin/python" -m pytest training/tests -q -p no:cacheprovider --junitxml="$reports/pytest.xml" "$@"
  echo "== python: ruff (pyproject.toml)"
  check ruff "$venv/bin/ruff" check --no-cache training
  echo "== python: import-linter (pyproject.toml: stages import only earlier stages)"
  check import-linter "$venv/bin/lint-imports" --no-cache
fi

echo "== web: dependencies"
if [ ! -x /usr/bin/chromium ]; then
  echo "installing chromium with apt (Playwright uses Debian's build, never its own download)"
  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) >/dev/null \
    || echo "chromium install failed" >&2
fi
lock_hash=$(sha256sum package-lock.json | cut -c1-16)
if [ ! -f node_modules/.lock-hash ] || [ "$(cat node_modules/.lock-hash)" != "$lock_hash" ]; then
  npm ci --no-audit --no-fund && echo "$lock_hash" > node_modules/.lock-hash
fi

echo "== web: build (wasm, then the production bundle)"
check build npm run build
built=$?
echo "== web: typecheck"
check typecheck npx tsc --noEmit
echo "== web: layers (dependency-cruiser)"
check depcruise npx depcruise src --config .dependency-cruiser.cjs
echo "== web: lint (eslint)"
check eslint npx eslint src tests scripts '*.config.*'
echo "== web: vitest"
npx vitest run --reporter=default --reporter=junit --outputFile.junit="$reports/vitest.xml"
if [ "$built" -eq 0 ]; then
  echo "== web: playwright"
  PLAYWRIGHT_JUNIT_OUTPUT_NAME="$reports/playwright.xml" npx playwright test --reporter=list,junit
fi

echo "== summary"
node scripts/junit-summary.mjs pytest="$reports/pytest.xml" ruff="$reports/ruff.xml" \
  import-linter="$reports/import-linter.xml" typecheck="$reports/typecheck.xml" vitest="$reports/vitest.xml" \
  build="$reports/build.xml" playwright="$reports/playwright.xml" depcruise="$reports/depcruise.xml" \
  eslint="$reports/eslint.xml"
