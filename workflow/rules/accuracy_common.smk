"""Targets of the opt-in accuracy study (config/accuracy.yaml)."""

from chuteflow.yaml_text import strict_load


def accuracy_settings():
    with open("config/accuracy.yaml") as handle:
        return strict_load(handle.read())


def accuracy_targets():
    scenes = accuracy_settings()["continuum"]["scenes"]
    return [
        *expand(results_path("accuracy/continuum_{study}.csv"), study=scenes),
        results_path("accuracy/continuum.png"),
        *(
            [results_path("accuracy/dem.csv"), results_path("accuracy/dem.png")]
            if "dem" in accuracy_settings()
            else []
        ),
    ]
