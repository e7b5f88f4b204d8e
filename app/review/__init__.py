"""Design review: comparing two wing designs and writing the review report (no Dash).

* :mod:`app.review.compare` — two designs and their engine results
  (``app.cache.cached_run``) -> a :class:`~app.review.compare.Comparison`: rows of
  quantity, unit, baseline, candidate, signed difference (candidate − baseline) and
  signed difference in % of ``|baseline|`` — planform, weights (lb), frequencies (Hz)
  with mode labels (matched by label where possible), governing margins (–), tip
  deflections (in) and twists (deg), lift (CL, span efficiency, lift in lbf), flutter
  and divergence speeds (ft/s) when present;
* :mod:`app.review.figures` — the overlaid figures of a comparison: weights as grouped
  bars (lb), both lift distributions on one axis (against y in in, or y / semispan when
  the planforms differ), frequencies as grouped bars (Hz);
* :mod:`app.review.report` — the self-contained HTML review report (plotly's JS inlined
  once, no network reference) of one design or of a comparison, and its PDF through
  headless Chromium.
"""
