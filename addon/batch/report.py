# SPDX-License-Identifier: GPL-3.0-or-later
"""A job's reports: ``OUT/report.json`` (every asset's record and the counts, rewritten as each asset
ends) and ``OUT/report.html`` (one self-contained page: a thumbnail per asset, its metrics and timings,
failures with their messages, grouped by status and sortable)."""

import base64
import html
import json
from pathlib import Path

from ..core.io import files

STATUSES = ("failed", "ok", "skipped")
# The HTML report's tables say these of each object (record 'objects'), with their headings.
METRICS = (("mapping", "Mapping"), ("stretch_l2", "L2 stretch"), ("stretch_max", "Max stretch"),
           ("overlapping", "Overlapping faces"), ("usage", "Square used"), ("texel_density", "Texels / unit"))
# What a failed asset (no preview) shows in its thumbnail's place: an image all the same, so every row has one.
NO_PREVIEW = ("data:image/svg+xml;base64," + base64.b64encode(
    b'<svg xmlns="http://www.w3.org/2000/svg" width="96" height="96"><rect width="96" height="96" fill="#ddd"/>'
    b'<text x="48" y="54" font-size="12" text-anchor="middle" fill="#777">no preview</text></svg>').decode())


def counts(records) -> dict:
    return {status: sum(record["status"] == status for record in records) for status in STATUSES}


def write_json(out: Path, records: list) -> Path:
    """``OUT/report.json`` (the records without their per-object details; what Blender printed is kept for
    failed assets, an ok one's is in its record.json), written atomically."""
    kept = ("input", "id", "status", "error", "outputs", "seconds", "message", "log", "input_hash",
            "settings_hash")
    report = {"assets": [{key: record[key] for key in kept if key in record and (key != "log" or record["status"]
                                                                             == "failed")} for record in records],
              **counts(records)}
    path = Path(out) / "report.json"
    with files.atomic_write(path) as temporary:
        Path(temporary).write_text(json.dumps(report, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    return path


def _thumbnail(out: Path, record: dict) -> str:
    """The asset's preview (the PNG named after its id) as a data URI, else the placeholder."""
    for output in record.get("outputs", []):
        path = Path(out) / output
        if path.name == f"{record['id']}.png" and path.is_file():
            return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode()
    return NO_PREVIEW


def _details(out: Path, record: dict) -> dict:
    """The asset's record.json where it has one (objects, timings), else the record itself."""
    try:
        return json.loads((Path(out) / record["id"] / "record.json").read_text())
    except (OSError, ValueError, KeyError):
        return record


def _cell(value) -> str:
    if value is None:
        return "–"
    if isinstance(value, float):
        return f"{value:.3f}"
    return html.escape(str(value))


def write_html(out: Path, records: list, title: str = "Textury batch report") -> Path:
    """``OUT/report.html``: every asset's thumbnail, status, metrics per object, stage timings and error,
    failures first; the columns sort when clicked. Self-contained (images inline, no script or style
    from elsewhere), so it can be mailed or archived."""
    rows = []
    order = {status: index for index, status in enumerate(STATUSES)}
    for record in sorted(records, key=lambda r: (order.get(r["status"], 9), r["id"])):
        details = _details(out, record)
        objects = details.get("objects") or []
        metrics = "".join(
            "<tr>" + f"<td>{html.escape(str(obj.get('object', '')))}</td>"
            + "".join(f"<td>{_cell(obj.get(key))}</td>" for key, _ in METRICS) + "</tr>" for obj in objects)
        heads = "".join(f"<th>{label}</th>" for _, label in METRICS)
        table = f"<table class='objects'><tr><th>Object</th>{heads}</tr>{metrics}</table>" if objects else ""
        timings = details.get("timings") or {}
        timing = ", ".join(f"{html.escape(name)} {seconds:.2f} s" for name, seconds in timings.items())
        error = f"<p class='error'>{html.escape(record['error'])}</p>" if record.get("error") else ""
        message = f"<p>{html.escape(record['message'])}</p>" if record.get("message") else ""
        rows.append(
            f"<tr class='asset {record['status']}' data-status='{record['status']}'>"
            f"<td><img class='thumbnail' alt='{html.escape(record['id'])}' src='{_thumbnail(out, record)}'></td>"
            f"<td>{html.escape(record['id'])}</td><td>{record['status']}</td>"
            f"<td data-value='{float(record.get('seconds') or 0):.3f}'>{float(record.get('seconds') or 0):.2f}</td>"
            f"<td><code>{html.escape(record['input'])}</code>{message}{error}{table}"
            f"<p class='timings'>{timing}</p></td></tr>")
    total = counts(records)
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<script>
window.scriptErrors = 0;
window.addEventListener("error", () => {{ window.scriptErrors += 1;
  document.documentElement.dataset.scriptErrors = String(window.scriptErrors); }});
</script>
<style>
body {{ font-family: sans-serif; margin: 1.5em; color: #222; }}
table.assets {{ border-collapse: collapse; width: 100%; }}
table.assets > tbody > tr > td, table.assets th {{ border-bottom: 1px solid #ccc; padding: 6px; vertical-align: top; }}
table.assets th {{ cursor: pointer; text-align: left; background: #f4f4f4; }}
tr.failed {{ background: #fff0f0; }} tr.skipped {{ color: #666; }}
img.thumbnail {{ width: 96px; height: 96px; object-fit: contain; background: #eee; }}
table.objects {{ border-collapse: collapse; font-size: 90%; margin-top: 4px; }}
table.objects td, table.objects th {{ border: 1px solid #ddd; padding: 2px 6px; }}
.error {{ color: #b00; font-weight: bold; }} .timings {{ color: #666; font-size: 85%; }}
</style></head>
<body data-assets="{len(records)}">
<h1>{html.escape(title)}</h1>
<p>{total['ok']} ok, {total['failed']} failed, {total['skipped']} skipped (done before, unchanged).
Click a heading to sort.</p>
<table class="assets"><thead><tr><th>Preview</th><th>Asset</th><th>Status</th><th>Seconds</th><th>Details</th></tr>
</thead><tbody>
{''.join(rows)}
</tbody></table>
<script>
document.querySelectorAll("table.assets th").forEach((heading, column) => {{
  heading.addEventListener("click", () => {{
    const body = document.querySelector("table.assets tbody");
    const key = row => {{ const cell = row.children[column]; return cell.dataset.value !== undefined ?
      parseFloat(cell.dataset.value) : cell.textContent; }};
    const rows = Array.from(body.children);
    const ascending = heading.dataset.order !== "up";
    rows.sort((a, b) => (key(a) > key(b) ? 1 : key(a) < key(b) ? -1 : 0) * (ascending ? 1 : -1));
    heading.dataset.order = ascending ? "up" : "down";
    rows.forEach(row => body.appendChild(row));
  }});
}});
window.addEventListener("load", () => {{
  const shown = Array.from(document.images).filter(image => image.complete && image.naturalWidth > 0);
  document.body.dataset.thumbnailsShown = String(shown.length);
}});
</script>
</body></html>
"""
    path = Path(out) / "report.html"
    with files.atomic_write(path) as temporary:
        Path(temporary).write_text(page, encoding="utf-8")
    return path
