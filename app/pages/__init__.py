"""Dash pages of the steerwing app, one module per page (``dash.register_page``).

`app.main` builds the Dash app and then imports every page module once; a page module
registers its page and its callbacks at import, so it must be imported after the app
exists (import `app.main` first, as gunicorn, ``python -m app`` and the tests do).
Pages import the app's shared modules (designs, forms, wing_figures, figures, cache,
components; the Design page also its layout and views, `app.design_layout` and
`app.design_views`), never `app.main` or each other.
"""
