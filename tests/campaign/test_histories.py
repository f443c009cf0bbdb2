"""Time-history files (linval.campaign.histories): the round trip keeps values,
units and meta; columns are required and NaN stays a value.
"""

from __future__ import annotations

import numpy as np
import pyarrow as pa
from numpy.testing import assert_array_equal

from linval.campaign import histories as histories_mod
from linval.campaign import read_histories
from linval.response import Response


def test_histories_round_trip_keeps_values_units_and_meta(tmp_path):
    t = np.linspace(0.0, 2.0, 9)
    r = Response(
        t,
        np.vstack([np.sin(t), np.cos(t)]),
        ("nonlinear.q", "input.eta"),
        ("rad/s", "rad"),
        "jsbsim",
        {"aircraft": "A4", "dt": np.float64(0.25)},
    )
    path = tmp_path / "h.parquet"
    histories_mod.write_histories(path, histories_mod.histories_payload(r))
    back = read_histories(path)
    assert_array_equal(back.time, r.time)
    assert_array_equal(back.values, r.values)  # float64 all the way: bit-exact
    assert back.names == r.names and back.units == r.units
    assert back.source == "jsbsim" and back.meta == {"aircraft": "A4", "dt": 0.25}
    # an analyst reading with pandas sees time and the signals as columns
    import pandas as pd

    assert list(pd.read_parquet(path).columns) == ["time", "nonlinear.q", "input.eta"]


def test_histories_columns_are_required_and_nan_stays_a_value(tmp_path):
    """Every column is declared non-nullable (Parquet "required": no definition levels), and
    a NaN sample, a value and not a null, is read back as NaN; a file of the earlier,
    nullable columns still reads."""
    import pyarrow.parquet as pq

    t = np.arange(5) * 0.5
    vals = np.vstack([[0.0, np.nan, 1.0, -np.inf, 2.0], t])
    r = Response(t, vals, ("nonlinear.q", "input.eta"), ("rad/s", "rad"), "jsbsim", {})
    path = tmp_path / "h.parquet"
    histories_mod.write_histories(path, histories_mod.histories_payload(r))
    pf = pq.ParquetFile(path)
    assert [f.nullable for f in pf.schema_arrow] == [False, False, False]
    assert [pf.schema.column(i).max_definition_level for i in range(3)] == [0, 0, 0]
    back = read_histories(path)
    assert_array_equal(back.values, vals)  # NaN and -inf where they were
    table = pq.read_table(path)
    old = tmp_path / "old.parquet"
    pq.write_table(
        table.cast(
            pa.schema([f.with_nullable(True) for f in table.schema], metadata=table.schema.metadata)
        ),
        old,
    )
    assert pq.ParquetFile(old).schema_arrow.field("time").nullable
    again = read_histories(old)
    assert_array_equal(again.values, vals)
    assert again.units == ("rad/s", "rad")
