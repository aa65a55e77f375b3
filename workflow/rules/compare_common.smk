"""The uncertainty bands of the DEM comparison: how many runs, and which band files a
figure reads (compare.smk)."""


def band_samples():
    """compare.band_samples: sampled runs per uncertainty band (0 or absent: no band)."""
    return config_checks.band_samples(config["compare"])


def compare_band_files(wildcards, name="band.csv"):
    """File ``name`` of the band of every angle of one e_n (none when bands are off)."""
    if band_samples() == 0:
        return []
    root = results_path(f"compare/{wildcards.scene}/en{wildcards.en}/{wildcards.size}")
    return [f"{root}/theta{a}/band/{name}" for e, a in sorted(set(dem_cases()))
            if e == wildcards.en]


def compare_band_option(wildcards, input):
    """``--band FILE...`` (one option, its files after it), or nothing when bands are off."""
    return f"--band {' '.join(input.bands)}" if input.bands else ""


def compare_slip_series(wildcards):
    """The case's timeseries.csv when compare.slip is 'series' (the scene names it and the
    continuum reads it), else nothing."""
    if config_checks.compare_slip(config) != "series":
        return []
    case = f"en{wildcards.en}/{wildcards.size}/theta{wildcards.theta}"
    return [results_path(f"analysis/{case}/timeseries.csv")]
