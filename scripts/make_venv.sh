#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Create (or reuse) a virtual environment for one Python version from a lock file.
#   scripts/make_venv.sh 3.13 .venv requirements/lock-py313.txt
# The environment is rebuilt only when the lock file's content changes (its hash is kept in the venv).
set -euo pipefail
version="$1"; venv="$2"; lock="$3"

find_python() {
    local candidate
    if candidate=$(command -v "python$version" 2>/dev/null) && "$candidate" -c 'import sys' >/dev/null 2>&1; then
        echo "$candidate"; return 0
    fi
    if command -v pyenv >/dev/null 2>&1; then
        local root; root=$(pyenv root)
        for candidate in "$root"/versions/"$version"*/bin/python"$version"; do
            if [ -x "$candidate" ] && "$candidate" -c 'import sys' >/dev/null 2>&1; then
                echo "$candidate"; return 0
            fi
        done
    fi
    return 1
}

want=$(sha256sum "$lock" | cut -d' ' -f1)
stamp="$venv/.textury-lock"
if [ -x "$venv/bin/python" ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
    exit 0
fi

if ! python=$(find_python); then
    echo "error: Python $version was not found." >&2
    echo "Install it (for example 'pyenv install $version' or your system's python$version package)" >&2
    echo "so that 'python$version' is on PATH or under 'pyenv root'/versions, then run make again." >&2
    exit 2
fi

echo "Creating $venv with $python from $lock (first run: about a minute)"
rm -rf "$venv"
"$python" -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$lock"
# The repository root on the venv's path, so scripts and tests import the `addon` package as it is here.
site=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
(cd "$(dirname "$0")/.." && pwd) > "$site/textury-repo.pth"
echo "$want" > "$stamp"
