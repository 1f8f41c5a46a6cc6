# Copyright 2026 The aeq_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

r"""
A monitor's CSV file of episodes: one row each, flushed as it is written.

A new file starts with the header; a file this monitor wrote before (its first line is the
header) is appended to; any other file is left as it is. Every field is written so that no
field can end a line or hide one, nor run in a shell that sources the file or in a spreadsheet
that opens it: a field holds letters, digits, spaces and ``_ . : / , - + @`` as they are, and
every other character (line breaks, ``$``, backticks, ``=``, ``;``, ``|``, ``&``, ``<``,
``>``, quotes, brackets, the backslash itself) as ``\xNN`` (or ``\uNNNN``); a field that
begins with ``-``, ``+`` or ``@`` and is not a number has that first character so written too,
so that no spreadsheet reads it as a formula.
"""

import csv
import os
from typing import Sequence

from aeq_ros.core.files import open_regular

# What a field holds as it is: inert in a shell line and in a spreadsheet cell.
_INERT_PUNCTUATION = frozenset(' _.:/,-+@')
_FORMULA_START = frozenset('-+@')


def _escaped(character: str) -> str:
    code = ord(character)
    return f'\\x{code:02x}' if code < 256 else f'\\u{code:04x}' if code < 0x10000 else \
        f'\\U{code:08x}'


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def csv_word(value) -> str:
    """Write a value as a CSV field: booleans in lower case, anything a shell runs escaped."""
    text = '' if value is None else str(value).lower() if isinstance(value, bool) else str(value)
    word = ''.join(character if character in _INERT_PUNCTUATION or
                   (character.isalnum() and character.isprintable()) else _escaped(character)
                   for character in text)
    if word[:1] in _FORMULA_START and not _is_number(text):
        word = _escaped(word[0]) + word[1:]
    return word


class EpisodeCsv:
    """An open CSV file of episodes with the given columns."""

    def __init__(self, path: str, columns: Sequence[str]):
        """Open ``path``; raise OSError or ValueError, saying why, when it cannot be used."""
        created = True
        try:
            handle = open_regular(path, os.O_RDWR | os.O_CREAT | os.O_EXCL)
        except FileExistsError:
            handle, created = open_regular(path, os.O_RDWR | os.O_APPEND), False
        self.file = os.fdopen(handle, 'r+', newline='', encoding='utf-8', errors='replace')
        try:
            first_line = '' if created else self.file.readline(4096)
            if not created and first_line.rstrip('\r\n') != ','.join(columns):
                raise OSError(f'{path} is not a CSV file of this monitor (its first line is '
                              'not its header); it is left as it is')
            self.writer = csv.writer(self.file)
            if created:
                self.write(columns)
        except (OSError, ValueError):
            self.close()
            raise

    def write(self, row: Sequence[str]) -> None:
        """Write one row and flush it (raises OSError)."""
        self.writer.writerow(row)
        self.file.flush()

    def close(self) -> None:
        """Close the file; a failure to close is not an error worth more than the data."""
        try:
            self.file.close()
        except OSError:
            pass
