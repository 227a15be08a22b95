"""The page's fixed parts, the same for every lesson: the column widths by browser width, the
key guard for sliders, and the status line's texts (a contract with the browser tests:
"Status: computing…" while working, "Status: up to date · run N" once the N-th computation is
on screen)."""
from __future__ import annotations

# Column widths [px] by browser width: the main panel (lesson picker, sliders, readout,
# exercises) on the left, the plots on the right (a chart gets the column minus ~20 px, ≥ 450 px
# from 1280 px up), the 3D arm in between, as wide as what is left.
LAYOUTS = ((1800, 400, 640), (1500, 380, 560), (0, 360, 500))   # (from width, left, right)


def column_widths(window_width: int) -> tuple[int, int]:
    return next((left, right) for w, left, right in LAYOUTS if window_width >= w)


STORAGE_KEY = "armlab.lesson"      # localStorage: the last lesson this browser opened
# viser's camera moves on the arrow, Page and WASD keys wherever they are pressed except in a
# text field (its document-level keydown listener), so arrow keys on a focused slider also
# turned the 3D view (and kept the software renderer busy for a quarter of a second per press).
# This one listener on <body> lets a key pressed on a slider reach the slider (React handles it
# below <body>) but not the camera (on the document, above). Static page code of ours, run
# once per page; nothing the browser sends is evaluated anywhere. On a focused slider thumb: keys stay with the slider (not viser's shortcuts), and PageUp /
# PageDown move it by PAGE_STEPS steps (as ARIA sliders do) instead of scrolling the panel: the
# page key becomes that many arrow keys on the thumb, one per task, which the slider handles itself.
PAGE_STEPS = 10
SLIDER_KEYS_GUARD = (
    '<img alt="" src="data:," style="display:none" onerror="if(!window.__armlabKeysGuard){'
    "window.__armlabKeysGuard=1;document.body.addEventListener('keydown',function(e){"
    "var t=e.target;if(!(t&amp;&amp;t.closest&amp;&amp;t.closest('[role=slider]')))return;"
    "e.stopPropagation();"
    "if((e.key==='PageUp'||e.key==='PageDown')&amp;&amp;e.isTrusted){e.preventDefault();"
    "var k=e.key==='PageUp'?'ArrowRight':'ArrowLeft';"
    # one arrow key per task, so that the slider has taken the last one before the next
    "(function f(n){if(n&lt;=0)return;t.dispatchEvent(new KeyboardEvent('keydown',{key:k,code:k,bubbles:true}));"
    f"setTimeout(function(){{f(n-1);}},0);}})({PAGE_STEPS});}}"
    "});}\">")
STATUS_COMPUTING = "Status: computing…"


def status_done(run: int) -> str:
    return f"Status: up to date · run {run}"
