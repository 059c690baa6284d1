"""The trials of an optimisation run, kept in an Optuna study in SQLite (``DIR/trials.db``, issue 14).

Every evaluated candidate is one completed Optuna trial: its parameters
(under the family's distributions), its value (the success rate on the
training starts, %) and the user attribute ``candidate``, its index in the
run's sequence of candidates. Each trial is written, complete, in one SQLite
transaction (Optuna's ``create_new_trial``), so a run killed at any moment
(SIGKILL included) keeps every trial it recorded and none half-written. The run's settings are the study's
user attribute ``settings``; a store made with other settings is refused.
The file opens in any Optuna tool (``optuna-dashboard sqlite:///DIR/trials.db``).
"""

from __future__ import annotations

import json
import sqlite3
import warnings
from pathlib import Path

from sqlalchemy.exc import SQLAlchemyError

from ..errors import InputError, quote_path
from ..model.families import Family
from .store import DamagedResult, StorageError

STUDY = "slipadapt-optimize"
"""Name of the study in the store."""
FORMAT = 1
"""Version of the store's layout; stored with the settings."""


def distributions(fam: Family) -> dict:
    """Optuna distributions of a family's parameters (log-scale floats, floats, categoricals)."""
    from optuna.distributions import CategoricalDistribution, FloatDistribution

    return {p.name: (CategoricalDistribution(list(p.choices)) if p.kind == "choice" else
                     FloatDistribution(p.low, p.high, log=p.kind == "log")) for p in fam.parameters}


def quiet_optuna():
    """Optuna, with its info logging and experimental-feature warnings off."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    return optuna


class TrialStore:
    """The trials of one run, in ``path`` (an SQLite file), for ``settings`` (a JSON-able dict)."""

    def __init__(self, path: Path, settings: dict, fam: Family):
        optuna = quiet_optuna()
        self.path = Path(path)
        self.family = fam
        self.dists = distributions(fam)
        existed = self.path.exists()
        if existed:
            self._check_sqlite()
        try:
            self.storage = optuna.storages.RDBStorage(f"sqlite:///{self.path}", skip_compatibility_check=False)
            if existed:
                self.study = optuna.load_study(study_name=STUDY, storage=self.storage)
            else:
                self.study = optuna.create_study(study_name=STUDY, storage=self.storage, direction="maximize")
                self.study.set_user_attr("settings", json.dumps(settings, sort_keys=True))
                self.study.set_user_attr("format", FORMAT)
        except KeyError:
            raise DamagedResult(f"{quote_path(self.path)} holds no slipadapt optimisation; "
                                "use another --out") from None
        except (sqlite3.Error, SQLAlchemyError, optuna.exceptions.StorageInternalError, RuntimeError) as e:
            raise DamagedResult(f"cannot use the trial store {quote_path(self.path)}: "
                                f"{str(e).splitlines()[0][:120]}") from None
        stored = self.study.user_attrs.get("settings")
        if stored is None:
            raise DamagedResult(f"{quote_path(self.path)} holds a study without slipadapt's settings")
        if json.loads(stored) != settings:
            old = json.loads(stored)
            changed = sorted(k for k in set(old) | set(settings) if old.get(k) != settings.get(k))
            raise InputError(f"{quote_path(self.path.parent)} holds a run made with other settings "
                             f"({', '.join(changed)}); use another --out or the same options")

    def _check_sqlite(self) -> None:
        """Refuse, read-only and before Optuna opens it (which would add its tables to any SQLite file), a
        file that is not a sound SQLite database holding this package's study."""
        try:
            con = sqlite3.connect(f"file:{self.path}?mode=ro", uri=True)
            try:
                ok = con.execute("PRAGMA quick_check").fetchone()
                tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
                ours = "studies" in tables and con.execute(
                    "SELECT COUNT(*) FROM studies WHERE study_name = ?", (STUDY,)).fetchone()[0] == 1
            finally:
                con.close()
        except sqlite3.Error as e:
            raise DamagedResult(f"the trial store {quote_path(self.path)} is not a readable SQLite file ({e}); "
                                "move it away to start afresh") from None
        if not ok or ok[0] != "ok":
            raise DamagedResult(f"the trial store {quote_path(self.path)} is damaged ({ok[0] if ok else '?'}); "
                                "move it away to start afresh")
        if not ours:
            raise DamagedResult(f"{quote_path(self.path)} holds no slipadapt optimisation; use another --out")

    def finished(self) -> dict[int, tuple[dict, float]]:
        """Every finished trial: candidate index → (parameters, value in %)."""
        optuna = quiet_optuna()
        done = {}
        for t in self.study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,)):
            done[int(t.user_attrs["candidate"])] = (dict(t.params), float(t.value))
        return done

    def add(self, rows: list[tuple[int, dict, float]]) -> None:
        """Record finished candidates (index, parameters, value in %), each complete in one transaction."""
        optuna = quiet_optuna()
        trials = [optuna.trial.create_trial(params=params, distributions=self.dists, value=value,
                                            user_attrs={"candidate": int(i)}) for i, params, value in rows]
        try:
            self.study.add_trials(trials)
        except (sqlite3.Error, SQLAlchemyError, optuna.exceptions.StorageInternalError) as e:
            raise StorageError(f"cannot write the trial store {quote_path(self.path)}: "
                               f"{str(e).splitlines()[0][:120]}") from None
