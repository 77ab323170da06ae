"""MkDocs hook: the Commands page ends with every command's help, generated from dnekit's
own parser, so that the page cannot drift from the program."""

import argparse
import os

MARKER = "<!-- dnekit-help -->"


def _helps() -> str:
    from dnekit.cli import _parser as build_parser

    os.environ["COLUMNS"] = "100"  # argparse wraps to the terminal's width
    parser = build_parser()
    blocks = [("dnekit", parser.format_help())]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            blocks += [
                (f"dnekit {name}", sub.format_help()) for name, sub in action.choices.items()
            ]
    return "\n".join(f"### `{name}`\n\n```text\n{text.rstrip()}\n```\n" for name, text in blocks)


def on_page_markdown(markdown, page, config, files):
    if MARKER in markdown:
        return markdown.replace(MARKER, _helps())
    return markdown
