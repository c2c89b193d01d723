"""Columns (dicts of equal-length sequences) to and from CSV, numbers round-tripping."""

import csv

import numpy as np


def _text(value):
    if isinstance(value, (bool, np.bool_)):
        return "1" if value else "0"
    if isinstance(value, (float, np.floating)):
        return repr(float(value))  # shortest text that reads back to the same double
    return str(value)


def write_columns(path, columns):
    """Writes {name: sequence} as CSV with a header row; every sequence as long as the first."""
    names = list(columns)
    lengths = {len(columns[name]) for name in names}
    if len(lengths) > 1:
        raise ValueError(f"{path}: columns differ in length: {sorted(lengths)}")
    with open(path, "w", newline="", encoding="utf-8") as file:
        writer = csv.writer(file)
        writer.writerow(names)
        for row in zip(*(columns[name] for name in names)):
            writer.writerow([_text(value) for value in row])


def read_columns(path):
    """{name: numpy array} of a CSV written by write_columns: numbers as float, text as str."""
    with open(path, newline="", encoding="utf-8") as file:
        rows = list(csv.reader(file))
    names, body = rows[0], rows[1:]
    columns = {}
    for index, name in enumerate(names):
        values = [row[index] for row in body]
        try:
            columns[name] = np.asarray([float(v) for v in values], dtype=np.float64)
        except ValueError:
            columns[name] = np.asarray(values)
    return columns


def stacked(tables, label_name, labels):
    """Several tables with the same columns as one, with a first column naming the source."""
    out = {label_name: []}
    for label, table in zip(labels, tables):
        length = len(next(iter(table.values())))
        out[label_name] += [label] * length
        for name, values in table.items():
            out.setdefault(name, []).extend(list(values))
    return out
