# Copyright 2026 artplan_ros maintainers
# SPDX-License-Identifier: Apache-2.0

"""Reading an input file with every failure as one error that names the file; fast YAML."""

from __future__ import annotations

from pathlib import Path

import yaml

#: libyaml's parser when PyYAML was built with it (the wheels are): the same documents and
#: errors as yaml.safe_load, about 15x faster (training.yaml: 3 ms instead of 40 ms, read by
#: the CLI and by the world node at every start)
_SAFE_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)


def load_yaml(text: str | bytes):
    """Return yaml.safe_load(text), parsed by libyaml when available (yaml.YAMLError as it)."""
    return yaml.load(text, Loader=_SAFE_LOADER)


def read_input_file(path: str | Path, what: str, error: type[Exception],
                    limit: int | None = None) -> bytes:
    """
    Read an input file whole; every failure is one error naming the file.

    The bytes of `path`; a missing file, a directory, a file over `limit` bytes or any
    other OS error raises `error("<path>: ...")`, naming `what` the file should have been.
    """
    path = Path(path)
    try:
        if limit is not None:
            size = path.stat().st_size
            if size > limit:
                raise error(f'{path}: file is {size} bytes, larger than the '
                            f'{limit}-byte limit: not a {what}')
        with open(path, 'rb') as fh:
            return fh.read() if limit is None else fh.read(limit + 1)
    except FileNotFoundError:
        raise error(f'{path}: no such {what}') from None
    except IsADirectoryError:
        raise error(f'{path}: is a directory, not a {what}') from None
    except OSError as exc:
        raise error(f'{path}: cannot read ({exc.strerror or exc})') from None
