#!/usr/bin/env bash
# Renders a report page headless with Debian's chromium; fails on a console error, an uncaught
# script error, a resource that fails to load, an image or inline SVG that does not render.
# Keeps a screenshot.
#
#   .ci/render-report.sh path/to/index.html out/report.png
#   .ci/render-report.sh --self-test     # shows that it fails on broken pages and passes a good one
#
# Installs nothing: CI installs chromium (apt-get install -y chromium) before calling this.
#
# How it checks: chromium's own log (--enable-logging) prints console messages without their
# level and says nothing about a broken <img>, so it cannot tell a broken page from a good one.
# Instead a copy of the page, beside it (so relative paths resolve the same), gets a small
# checker script as the first thing in <head>: it records console.error/console.assert calls,
# uncaught errors and rejections, failed resource loads and CSP violations; after load it opens
# every <details>, and checks that every <img> decoded (naturalWidth > 0) and every <svg> has a
# visible box and drawn content. It writes its verdict into the DOM, read back with --dump-dom.
# Network access is blocked, so a page that needs the network fails too. The screenshot is of
# the original page, not of the copy.
set -euo pipefail

if [[ ${1:-} == --self-test ]]; then
    # Each page must get the verdict named after it; run in a scratch folder.
    dir=$(mktemp -d)
    trap 'rm -rf "$dir"' EXIT
    head='<!DOCTYPE html><html><head><meta charset="utf-8"><title>t</title></head><body><p>text</p>'
    echo "$head"'<svg width="20" height="20"><rect width="20" height="20"/></svg></body></html>' >"$dir/good.html"
    echo "$head"'<script>console.error("deliberate")</script></body></html>' >"$dir/console-error.html"
    echo "$head"'<script>notDefined()</script></body></html>' >"$dir/uncaught.html"
    echo "$head"'<img src="missing.png" alt="x"></body></html>' >"$dir/missing-image.html"
    echo "$head"'<img src="data:image/png;base64,AAAA" alt="x"></body></html>' >"$dir/corrupt-image.html"
    echo "$head"'<img src="http://example.com/x.png" alt="x"></body></html>' >"$dir/network-image.html"
    echo "$head"'<svg width="0" height="0"></svg></body></html>' >"$dir/empty-svg.html"
    failed=0
    for page in "$dir"/*.html; do
        name=$(basename "$page" .html)
        if "$0" "$page" "$dir/$name.png" >"$dir/$name.log" 2>&1; then got=pass; else got=fail; fi
        want=fail
        [[ $name == good ]] && want=pass
        if [[ $got == "$want" && -s $dir/$name.png ]]; then
            echo "render-report self-test: $name: $got, as it should"
        else
            echo "render-report self-test: $name: $got, expected $want (or no screenshot):" >&2
            sed 's/^/  /' "$dir/$name.log" >&2
            failed=1
        fi
    done
    exit "$failed"
fi
if [[ $# -ne 2 ]]; then
    echo "usage: $0 INDEX_HTML OUTPUT_PNG   or   $0 --self-test" >&2
    exit 2
fi
page=$1
png=$2
if [[ ! -f $page ]]; then
    echo "render-report: $page: no such file" >&2
    exit 2
fi
browser=$(command -v chromium || command -v chromium-browser || true)
if [[ -z $browser ]]; then
    echo "render-report: chromium not found (CI installs it with: apt-get install -y chromium)" >&2
    exit 2
fi

page_dir=$(cd "$(dirname "$page")" && pwd)
page_abs="$page_dir/$(basename "$page")"
mkdir -p "$(dirname "$png")"
work=$(mktemp -d)
check_copy="$page_dir/.render-check-$$.html"
# shellcheck disable=SC2317 # called by the trap
cleanup() { rm -rf "$work" "$check_copy"; }
trap cleanup EXIT

cat >"$work/checker.html" <<'EOF'
<script>
(function () {
  var problems = [];
  var note = function (p) { problems.push(String(p)); };
  var origError = console.error, origAssert = console.assert;
  console.error = function () { note("console.error: " + Array.prototype.join.call(arguments, " ")); return origError.apply(console, arguments); };
  console.assert = function (ok) { if (!ok) note("console.assert failed: " + Array.prototype.slice.call(arguments, 1).join(" ")); return origAssert.apply(console, arguments); };
  window.addEventListener("error", function (e) {
    if (e.target && e.target !== window) {
      note("failed to load <" + e.target.tagName.toLowerCase() + "> " + (e.target.currentSrc || e.target.src || e.target.href || (e.target.getAttribute && e.target.getAttribute("href")) || ""));
    } else {
      note("uncaught error: " + e.message + " at " + e.filename + ":" + e.lineno);
    }
  }, true);
  window.addEventListener("unhandledrejection", function (e) { note("unhandled rejection: " + e.reason); });
  document.addEventListener("securitypolicyviolation", function (e) { note("CSP violation: " + e.blockedURI); });
  window.addEventListener("load", function () {
    setTimeout(function () {
      document.querySelectorAll("details").forEach(function (d) { d.open = true; });
      Array.prototype.forEach.call(document.images, function (img) {
        if (!img.complete || img.naturalWidth === 0) note("image does not render: " + (img.currentSrc || img.src || "(no src)"));
      });
      var svgs = Array.prototype.filter.call(document.querySelectorAll("svg"), function (s) { return !s.parentElement.closest("svg"); });
      svgs.forEach(function (svg, i) {
        var box = svg.getBoundingClientRect(), drawn = { width: 0, height: 0 };
        try { drawn = svg.getBBox(); } catch (err) { note("svg " + (i + 1) + ": " + err); }
        if (box.width < 1 || box.height < 1 || drawn.width < 1 || drawn.height < 1) {
          note("svg " + (i + 1) + " (" + (svg.getAttribute("aria-label") || "unlabelled") + ") does not render");
        }
      });
      var out = document.createElement("pre");
      out.id = "render-check-verdict";
      out.textContent = problems.length ? "RENDER-CHECK FAIL\n" + problems.join("\n") : "RENDER-CHECK OK " + svgs.length + " svg " + document.images.length + " img";
      document.documentElement.appendChild(out);
    }, 0);
  });
})();
</script>
EOF

# The checker goes right after <head> (or first, if the page has none), before anything loads.
awk -v checker="$work/checker.html" '
    BEGIN { while ((getline line < checker) > 0) script = script line "\n" }
    !done && match(tolower($0), /<head([ \t][^>]*)?>/) {
        print substr($0, 1, RSTART + RLENGTH - 1) "\n" script substr($0, RSTART + RLENGTH); done = 1; next
    }
    { print }
    END { if (!done) exit 3 }
' "$page_abs" >"$check_copy" || {
    { cat "$work/checker.html"; cat "$page_abs"; } >"$check_copy"
}

# shellcheck disable=SC2054 # the comma in --window-size is chromium's, not an array separator
flags=(
    --headless --no-sandbox --disable-gpu --no-first-run
    --disable-background-networking --disable-component-update --disable-sync --disable-quic
    --host-resolver-rules="MAP * ~NOTFOUND"
    --hide-scrollbars --window-size=1400,3000
)

set +e
timeout 120 "$browser" "${flags[@]}" --user-data-dir="$work/profile-check" \
    --enable-logging=stderr --v=0 --virtual-time-budget=10000 \
    --dump-dom "file://$check_copy" >"$work/dom.html" 2>"$work/check.log"
check_rc=$?
set -e
if [[ $check_rc -ne 0 ]]; then
    echo "render-report: chromium failed (exit $check_rc) while checking $page" >&2
    tail -20 "$work/check.log" >&2
    exit 1
fi
# Console messages for the record (chromium logs them without their level).
grep -F ':CONSOLE' "$work/check.log" | sed 's/^/render-report: console: /' >&2 || true

verdict=$(sed -n '/<pre id="render-check-verdict">/,/<\/pre>/p' "$work/dom.html" \
    | sed -e 's/<[^>]*>//g' -e 's/&lt;/</g' -e 's/&gt;/>/g' -e 's/&amp;/\&/g')
if [[ -z $verdict ]]; then
    echo "render-report: $page: the checker did not run (page never finished loading?)" >&2
    exit 1
fi
if [[ $verdict != "RENDER-CHECK OK"* ]]; then
    echo "render-report: $page does not render cleanly:" >&2
    printf '  %s\n' "${verdict//$'\n'/$'\n'  }" >&2
    fail=1
else
    echo "render-report: $page: ${verdict#RENDER-CHECK OK }, no console errors"
    fail=0
fi

# The screenshot is kept either way: it is what shows what went wrong.
set +e
timeout 120 "$browser" "${flags[@]}" --user-data-dir="$work/profile-shot" \
    --virtual-time-budget=10000 --screenshot="$png" "file://$page_abs" \
    >"$work/shot.log" 2>&1
shot_rc=$?
set -e
if [[ $shot_rc -ne 0 || ! -s $png ]]; then
    echo "render-report: no screenshot written to $png (chromium exit $shot_rc)" >&2
    tail -20 "$work/shot.log" >&2
    exit 1
fi
echo "render-report: screenshot $png"
exit "$fail"
