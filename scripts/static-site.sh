#!/usr/bin/env bash
# A static build of the lab in dist/, servable by any static host (GitHub Pages, `python3 -m
# http.server -d dist`, a CDN) from any path: dist/web/ is the lab (web/, with embed.html),
# dist/pkg/ the npm package, and the lab reaches it by the relative path ../pkg/ it already uses;
# dist/index.html sends the site's root to the lab. Nothing outside dist/ is needed.
# Usage: scripts/static-site.sh            (builds pkg/ first with scripts/package.sh)
#        SKIP_PACKAGE=1 scripts/static-site.sh   (uses the pkg/ already built)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${SKIP_PACKAGE:-0}" != 1 ] || [ ! -f pkg/pushwork_bg.wasm ]; then
    scripts/package.sh
fi
rm -rf dist
mkdir -p dist/web dist/pkg
cp -r web/. dist/web/
cp pkg/pushwork.js pkg/pushwork_bg.wasm pkg/pushwork.d.ts pkg/package.json pkg/README.md pkg/LICENSE dist/pkg/
cp -r pkg/policies dist/pkg/
# Only relative references may reach pkg/: a leading "/pkg/" would break under a project path.
if grep -rnE "['\"(]/(pkg|web)/" dist/web --include=*.js --include=*.html --include=*.css; then
    echo "static-site: an absolute path above would not work under a project path" >&2
    exit 1
fi
cat >dist/index.html <<'HTML'
<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>pushwork lab</title>
<meta http-equiv="refresh" content="0; url=web/">
<link rel="icon" href="data:,">
<link rel="canonical" href="web/">
</head>
<body><p><a href="web/">The pushwork lab</a> · <a href="web/embed.html">a policy playing, embedded</a></p></body>
</html>
HTML
# GitHub Pages: serve the files as they are (no Jekyll).
touch dist/.nojekyll
# Not for git: a build output.
echo '*' >dist/.gitignore
echo "dist/: $(find dist -type f | wc -l) files, $(du -sb dist | cut -f1) bytes"
