"""Renderings of a verification ``Report``: ``text`` (summary), ``json`` (schema
``showc.verify.report`` v1), ``junit``, ``plot`` (the only matplotlib importer) and ``html``.

Functions of a ``showc.verify.records.Report``; ``Report``'s own methods (``summary``,
``to_dict``, ``to_json``, ``to_junit``, ``plot``) delegate here.
"""
