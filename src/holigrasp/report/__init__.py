"""The pipeline report: HTML and Markdown built from the artifacts, never typed in."""
