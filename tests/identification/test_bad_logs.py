"""Every bad log is one line naming the column or row, exit 2 — never a traceback."""

import pytest

from fcc_pin.cli import main

HEADER = "t,q_1,q_2,dq_1,dq_2,tau_1,tau_2,comment"


def rows(n=30):
    return [f"{0.001 * k!r},0.1,0.2,0.0,0.0,1.0,2.0,x" for k in range(n)]


CASES = {
    "missing-column": ("t,q_1,q_2,tau_1\n" + "\n".join("0.1,0,0,0" for _ in range(3)),
                       "no column 'tau_2': expected t, q_1 … q_2, tau_1 … tau_2"),
    "no-time": ("q_1,q_2,tau_1,tau_2\n1,2,3,4", "no column 't' (time, s)"),
    "half-the-velocities": ("t,q_1,q_2,dq_1,tau_1,tau_2\n0,0,0,0,0,0",
                            "no column 'dq_2'"),
    "too-few-joints": ("t,q_1,tau_1\n0,0,0", "has columns q_1 … q_1 (1 joints); robot "
                       "'paper-2dof' has 2 joints: expected q_1 … q_2"),
    "too-many-joints": (HEADER.replace(",comment", ",tau_3") + "\n0,0,0,0,0,0,0,0",
                        "has column 'tau_3'; robot 'paper-2dof' has 2 joints"),
    "non-monotonic-time": (HEADER + "\n" + "\n".join(rows()[:5] + [rows()[3]] + rows()[6:]),
                           "row 7, column 't' = 0.003 is not after row 6's 0.004: expected "
                           "strictly increasing time"),
    "nan": (HEADER + "\n" + "\n".join(rows()[:9] + ["0.009,0.1,nan,0,0,1,2,x"]),
            "row 11, column 'q_2' = 'nan': expected a finite number"),
    "text": (HEADER + "\n" + "\n".join(rows()[:2] + ["0.002,0.1,0.2,0,0,one,2,x"]),
             "row 4, column 'tau_1' = 'one': expected a finite number"),
    "ragged-row": (HEADER + "\n" + "\n".join(rows()[:2] + ["0.002,0.1"]),
                   "row 4 has 2 fields; the header has 8"),
    "too-few-samples": (HEADER + "\n" + "\n".join(rows(5)),
                        "has 5 samples; expected at least 21 (the filter's --window)"),
    "empty": ("", "is empty: expected a header line"),
}


@pytest.mark.parametrize("command", ["replay", "identify"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_log_is_one_line_exit_2(case, command, tmp_path, capsys):
    text, message = CASES[case]
    path = tmp_path / f"{case}.csv"
    path.write_text(text + ("\n" if text else ""))
    extra = ["--friction", "sigmoid"] if command == "identify" else []
    assert main([command, "--log", str(path), *extra]) == 2
    err = capsys.readouterr().err
    assert err == f"fcc-pin: error: --log {str(path)!r}: {message}" + err[err.index(message)
                                                                          + len(message):]
    assert err.count("\n") == 1 and "Traceback" not in err


def test_missing_file_and_bad_window_and_existing_out(tmp_path, capsys):
    assert main(["replay", "--log", str(tmp_path / "none.csv")]) == 2
    assert "cannot be read (No such file or directory)" in capsys.readouterr().err
    good = tmp_path / "good.csv"
    good.write_text(HEADER + "\n" + "\n".join(rows()) + "\n")
    assert main(["replay", "--log", str(good), "--window", "20"]) == 2
    assert capsys.readouterr().err == (
        "fcc-pin: error: --window = 20: expected an odd number of samples >= 5\n")
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("x")
    assert main(["replay", "--log", str(good), "--out", str(tmp_path / "full")]) == 2
    assert "already exists and is not empty" in capsys.readouterr().err
    assert main(["replay", "--log", str(good)]) == 0  # the good log is fine
