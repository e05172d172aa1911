"""Sphinx configuration of fikm_ros's documentation (MyST Markdown, as rosdoc2 builds it)."""
project = 'fikm_ros'
author = 'fikm_ros developers'
extensions = ['myst_parser']
source_suffix = {'.md': 'markdown'}
myst_heading_anchors = 3
exclude_patterns = ['_build']
html_theme = 'alabaster'
suppress_warnings = ['myst.header']
