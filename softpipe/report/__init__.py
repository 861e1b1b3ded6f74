"""``python -m softpipe.report``: each technique of the lecture, its variants timed and
scored against ground truths that are independent of the rasterizer (docs/report.md).

- :mod:`.references`: the ground truths (float64 NumPy ray tracing and closed forms);
- :mod:`.techniques`: per technique its scene, reference and variants;
- :mod:`.measure`: timing (median of >= 5 runs after a warm-up, compile time apart);
- :mod:`.metrics`: RMSE, PSNR, max error, share of pixels off by > 1/255, IoU, Pareto;
- :mod:`.runner`: one technique, every variant timed and scored;
- :mod:`.output`: Markdown, CSV, JSON, plots (matplotlib, optional);
- :mod:`.notebook`: one technique run small and shown as its table in a notebook;
- :mod:`.table`: the result a notebook gets back, printing as Markdown, shown as HTML;
- ``__main__``: the command line.
"""
