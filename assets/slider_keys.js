/* steerwing: remember when a key was last pressed on a slider, so that the Design page's
   slider callbacks (app/design_layout.py sync_js) tell a keyboard burst (arrow keys: coalesced,
   only the last value is solved) from a mouse change (handed on at once).  Installed at page
   load, before the first key press. */
(function () {
    if (window._steerwingSliderKeys) { return; }
    window._steerwingSliderKeys = true;
    document.addEventListener('keydown', function (e) {
        if (e.target && e.target.closest && e.target.closest('.design-slider, [role=slider]')) {
            window._steerwingSliderKeyAt = performance.now();
        }
    }, true);
})();
