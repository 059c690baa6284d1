"""``explorer.html``: one self-contained page from the explorer's payload (issue 16).

The page inlines Plotly's JavaScript (from the ``plotly`` package, no CDN),
the payload of :mod:`slipadapt.study.explorer_data` as JSON, and the
explorer's own script and style (``explorer_assets/``). The payload's
``pool`` of large blocks comes after the script, so that the page starts
before the browser has read them. Its
Content-Security-Policy allows no network request, so it works offline and
cannot leak a request even by mistake.
"""

from __future__ import annotations

import html
import json
import math
from importlib import resources

CSP = ("default-src 'none'; script-src 'unsafe-inline' 'unsafe-eval'; style-src 'unsafe-inline'; "
       "img-src data: blob:; font-src data:; connect-src data: blob:; worker-src blob:")
"""What the page may load: only what it carries inline (Plotly needs ``unsafe-eval``, its icons ``data:``)."""
TABS = (("angle", "Angle rule sets"), ("stiffness", "Stiffness rule sets"), ("pairs", "Pairs (Table 3)"),
        ("search", "Search"), ("robustness", "Robustness"), ("environment", "Environments"),
        ("learners", "Learners"), ("gaits", "Gaits"))
"""The page's tabs: the learners (which share the map and lifetime viewer) and the studies of issues 7–10."""


def _asset(name: str) -> str:
    return resources.files("slipadapt.study").joinpath("explorer_assets", name).read_text(encoding="utf-8")


def _inline_script(code: str) -> str:
    # "</script" inside the code would end the element early; "<\/" is the same text to JavaScript.
    # "<!--" would switch the HTML parser into a mode where "<script" nests; no rewrite is safe in code.
    if "<!--" in code:
        raise ValueError("a script to inline holds '<!--', which HTML parsers treat specially")
    return code.replace("</script", "<\\/script").replace("</SCRIPT", "<\\/SCRIPT")


def plotly_js() -> str:
    """Plotly's minified bundle, as the installed ``plotly`` package ships it."""
    from plotly.offline import get_plotlyjs

    return get_plotlyjs()


def _finite(obj):
    """``obj`` with every NaN or infinity replaced by None (JSON has neither; the page shows "–")."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def render(payload: dict) -> str:
    """The whole page for ``payload`` (:func:`slipadapt.study.explore.build_payload`)."""
    core = {k: v for k, v in payload.items() if k != "pool"}
    data = json.dumps(_finite(core), separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    pool = json.dumps(payload.get("pool", []), separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    tabs = "".join(f'<button type="button" data-tab="{key}" aria-selected="false">{html.escape(label)}</button>'
                   for key, label in TABS)
    panels = "".join(f'<section class="panel" id="panel-{key}" hidden></section>' for key, _ in TABS)
    title = f"slipadapt explorer: {html.escape(str(payload['meta'].get('source', '')))}"
    return f"""<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="{CSP}">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<style>{_asset("explorer.css")}</style>
</head>
<body>
<header>
<h1>slipadapt explorer</h1>
<div id="meta"></div>
<div id="links"></div>
</header>
<nav aria-label="parts of the study">{tabs}</nav>
<main>
<div id="panels">{panels}</div>
<section id="viewer" aria-live="polite">
<h2 id="sel-title">…</h2>
<dl class="numbers">
<dt>successes (stored)</dt><dd><span id="sel-successes">–</span> of {len(payload['baseline']['stable'])} starts
 (<span id="sel-rate">–</span>); the map shows <span id="sel-map-successes">–</span></dd>
<dt>rank</dt><dd id="sel-rank">–</dd>
<dt>paper</dt><dd id="sel-paper">–</dd>
<dt>baseline, no learning</dt>
<dd>ours <span id="sel-baseline">–</span>; paper <span id="sel-paper-baseline">–</span></dd>
</dl>
<div id="map" class="plot"></div>
<p class="note" id="map-note"></p>
<div id="life" hidden>
<h2>Lifetime</h2>
<p id="life-summary"></p>
<p class="note" id="life-note"></p>
<div id="life-plots"><div id="life-path" class="plot"></div><div id="life-series" class="plot"></div></div>
<p>Run it yourself: <code id="life-command"></code></p>
<div class="scroll short"><table id="life-table" class="rules"></table></div>
</div>
</section>
</main>
<script>{_inline_script(plotly_js())}</script>
<script type="application/json" id="payload">{data}</script>
<script>{_inline_script(_asset("explorer.js"))}</script>
<script type="application/json" id="pool">{pool}</script>
</body>
</html>
"""
