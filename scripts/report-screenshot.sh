#!/usr/bin/env bash
# Renders every report.html under DIR in headless Chromium and checks that the page loads whole: every
# figure decodes (no broken image: each <img> complete with naturalWidth > 0, as many as the page has
# <figure>s, at least one), and no error reaches the console (script errors, failed resources,
# console.error/warn). A screenshot of each page goes to OUT (default target/report-screenshots/).
#   scripts/report-screenshot.sh DIR [OUT]      # DIR: a run folder, or the demo's folder of three
# Without Chromium (Debian's `chromium`) it says so and exits 0, except under CI (CI set), where it fails:
# .ci/run installs it.
set -euo pipefail
dir=${1:?usage: scripts/report-screenshot.sh DIR [OUT]}
out=${2:-target/report-screenshots}
browser=""
for b in chromium chromium-browser google-chrome; do
  if command -v "$b" >/dev/null 2>&1; then
    browser=$(command -v "$b")
    break
  fi
done
if [ -z "$browser" ]; then
  if [ -n "${CI:-}" ]; then
    echo "report-screenshot: chromium not found (CI installs it: apt-get install chromium)" >&2
    exit 1
  fi
  echo "report-screenshot: skipped, chromium not found (apt-get install chromium)"
  exit 0
fi
mkdir -p "$out"
exec python3 - "$browser" "$dir" "$out" <<'PY'
import json, os, re, subprocess, sys, tempfile

browser, root, out = sys.argv[1:4]
# Runs first in <head>: records script errors, failed resources and console errors/warnings, then on load
# writes what it saw and the state of every image into the page, which --dump-dom prints.
PROBE = """<script>(function(){
var errs=[];
window.addEventListener('error',function(e){var t=e.target;
 if(t&&t!==window&&t.tagName){errs.push('failed to load: '+t.tagName+' '+String(t.src||t.href||'').slice(0,60));}
 else{errs.push('error: '+e.message);}},true);
window.addEventListener('unhandledrejection',function(e){errs.push('unhandled rejection: '+e.reason);});
['error','warn'].forEach(function(k){var o=console[k];console[k]=function(){
 errs.push('console.'+k+': '+Array.prototype.join.call(arguments,' '));o.apply(console,arguments);};});
window.addEventListener('load',function(){var imgs=document.images,bad=[];
 for(var i=0;i<imgs.length;i++){var m=imgs[i];if(!m.complete||m.naturalWidth===0){bad.push(m.alt.slice(0,70));}}
 var p=document.createElement('pre');p.id='unsatdem-check';
 p.textContent=JSON.stringify({images:imgs.length,broken:bad,errors:errs,
  figures:document.getElementsByTagName('figure').length});
 document.body.appendChild(p);});
})();</script>"""
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
         "--no-first-run", "--hide-scrollbars", "--virtual-time-budget=10000",
         "--enable-logging=stderr", "--v=0"]


def chromium(args, cwd):
    return subprocess.run([browser, *FLAGS, *args], capture_output=True, text=True, timeout=120,
                          cwd=cwd)


pages = sorted(os.path.join(d, f) for d, _, fs in os.walk(root) for f in fs if f == "report.html")
if not pages:
    sys.exit(f"report-screenshot: no report.html under {root}")
failed = 0
with tempfile.TemporaryDirectory() as tmp:
    for page in pages:
        html = open(page, encoding="utf-8").read()
        if "<head>" not in html:
            print(f"FAIL {page}: no <head>")
            failed += 1
            continue
        probe = os.path.join(tmp, "probe.html")
        with open(probe, "w", encoding="utf-8") as f:
            f.write(html.replace("<head>", "<head>" + PROBE, 1))
        run = chromium(["--dump-dom", "file://" + probe], tmp)
        m = re.search(r'<pre id="unsatdem-check">(.*?)</pre>', run.stdout, re.S)
        if not m:
            print(f"FAIL {page}: the page did not finish loading (exit {run.returncode})")
            print(run.stderr[-2000:])
            failed += 1
            continue
        text = m.group(1).replace("&quot;", '"').replace("&lt;", "<").replace("&gt;", ">")
        check = json.loads(text.replace("&amp;", "&"))
        # Chromium's own log of console messages the probe could not see (e.g. blocked content).
        console = [l for l in run.stderr.splitlines()
                   if "CONSOLE" in l and re.search(r"Uncaught|Failed to load|ERR_|Refused", l)]
        problems = [f"broken image: {b}" for b in check["broken"]] + check["errors"] + console
        if check["images"] != check["figures"] or check["images"] == 0:
            problems.append(f"{check['images']} images for {check['figures']} figures")
        name = os.path.relpath(os.path.dirname(os.path.abspath(page)), os.path.abspath(root))
        shot = os.path.abspath(os.path.join(out, ("report" if name == "." else name.replace(os.sep, "-")) + ".png"))
        chromium([f"--screenshot={shot}", "--window-size=1100,2400", "file://" + os.path.abspath(page)], tmp)
        if problems:
            failed += 1
            print(f"FAIL {page}: " + "; ".join(problems))
        else:
            print(f"ok   {page}: {check['images']} figures load, no console errors; screenshot {shot}")
sys.exit(1 if failed else 0)
PY
