"""What a request does, once: plain functions taking validated schema objects and returning results.

The REST routers (``app.api``), the HTML pages (``app.web``), the job kinds (``app.jobs.kinds``) and
the CLI (``app.cli``) all call these; none of them calls another edge's handlers or unwraps an HTTP
response. Modules: ``headon`` (analytical solve, result dict, C2 correction, sweep), ``numerical``
(time-domain ram), ``rules`` (IACS UR I2), ``shoulder`` (1D estimate, UR I2 glancing load),
``studies`` (floe-size study), ``report`` (the data behind the HTML report), ``jobs`` (submit, read,
list, cancel). Submodules are not imported here, so a job worker imports only what it needs.
"""
