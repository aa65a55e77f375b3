"""Targets of the opt-in accuracy study (config/accuracy.yaml)."""

import yaml


def accuracy_settings():
    with open("config/accuracy.yaml") as handle:
        return yaml.safe_load(handle)


def accuracy_targets():
    scenes = accuracy_settings()["continuum"]["scenes"]
    return [
        *expand("results/accuracy/continuum_{study}.csv", study=scenes),
        "results/accuracy/continuum.png",
        *(
            ["results/accuracy/dem.csv", "results/accuracy/dem.png"]
            if "dem" in accuracy_settings()
            else []
        ),
    ]
