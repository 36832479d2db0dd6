"""SAE J211-1 channel frequency class (CFC) filters, phaseless (docs/criteria.md).

The filter is SAE J211-1 (and ISO 6487) Appendix C: a 2-pole Butterworth low-pass,
designed by the bilinear transform with pre-warping::

    omega_d = 2 pi * CFC * 2.0775                [rad/s]
    omega_a = sin(omega_d T / 2) / cos(omega_d T / 2) = tan(omega_d T / 2),  T = 1/fs
    a0 = omega_a^2 / (1 + sqrt(2) omega_a + omega_a^2),   a1 = 2 a0,   a2 = a0
    b1 = -2 (omega_a^2 - 1) / (1 + sqrt(2) omega_a + omega_a^2)
    b2 = (-1 + sqrt(2) omega_a - omega_a^2) / (1 + sqrt(2) omega_a + omega_a^2)
    y_n = a0 x_n + a1 x_{n-1} + a2 x_{n-2} + b1 y_{n-1} + b2 y_{n-2}

run forward over the record and then backward over the result, which gives zero phase
and 4 poles: the magnitude response is ``|H_2pole(f)|^2``, -3 dB at about 5/3 CFC
(J211 Table 1: CFC 60 -> 100 Hz, 180 -> 300 Hz, 600 -> 1 000 Hz, 1000 -> 1 650 Hz). The
design formula gives 2.0775 (sqrt 2 - 1)^(1/4) CFC = 1.6667 CFC at high sample rates,
which is 1 666.7 Hz for CFC 1000: 1 % above the 1 650 Hz that Table 1 lists. At
fs = 10 CFC the bilinear warping moves the -3 dB point up by about 5 %.

Start-up (J211-1 leaves the choice to the user and asks that it be stated). The
recursion needs two past inputs and outputs before the first sample; here:

* ``startup="mirror"`` (default): each end is extended by a point-reflected copy of the
  record, ``2 x_0 - x_k`` before the start and ``2 x_end - x_{end-k}`` after the end
  (value and slope continuous at the joint), of length ``PAD_TIME_CONSTANTS`` (20) time
  constants of the 2-pole filter (``-1/ln r`` samples, ``r`` the pole radius; about
  2.2 fs/CFC samples), or the whole record less one sample if it is shorter. The
  recursion starts in steady state at the first padded value, runs forward and backward
  over the padded record, and the padding is trimmed. This is ``scipy.signal.filtfilt``
  with ``padtype="odd"`` and that pad length. A constant passes unchanged, and so does
  a straight line (the extension is the same line).
* ``startup="none"``: no padding; the recursion starts as if the first sample had been
  held forever (state = steady state at ``x_0``), and the backward pass likewise from the
  last forward output. A constant passes unchanged; a record that does not start at rest
  shows a start-up transient of a few time constants at each end.

Sample rate: J211-1 recommends at least 10 x F_H (F_H = CFC) for simple reconstruction;
:func:`cfc_filter` refuses ``fs < 10 CFC``. The design itself breaks down at
``fs <= 2 x 2.0775 CFC``, where ``omega_a`` is no longer finite and positive.

Channel classes before criteria: :data:`CHANNEL_CFC` and :func:`filter_channel`.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
from scipy import signal as _signal

from sbhm._checks import finite, series, time_column
from sbhm.errors import InputError

#: The channel frequency classes of SAE J211-1.
CFC_CLASSES: tuple[int, ...] = (60, 180, 600, 1000)

#: Design constant of J211-1 Appendix C: omega_d = 2 pi CFC * 2.0775.
DESIGN_FACTOR = 2.0775

#: Minimum sample rate as a multiple of the CFC (J211-1: at least 10 x F_H).
MIN_FS_PER_CFC = 10.0

#: Length of the "mirror" padding, in time constants of the 2-pole filter.
PAD_TIME_CONSTANTS = 20.0

#: Nominal -3 dB frequencies F_N [Hz] of the phaseless filter, SAE J211-1 Table 1.
NOMINAL_F3DB_HZ: dict[int, float] = {60: 100.0, 180: 300.0, 600: 1000.0, 1000: 1650.0}

#: Default channel class per channel kind, applied before criteria (crash practice).
#:
#: Sources:
#:
#: * ``head_acceleration`` 1000 — SAE J211-1 Appendix E (head accelerations), and the
#:   class for HIC in FMVSS 208 / 49 CFR 572.
#: * ``neck_force`` 600 — FMVSS 208 S6.6 filters the upper-neck forces at CFC 600, and
#:   the neck limits used here are FMVSS 208's, so the two go together (SAE J211-1
#:   Appendix E lists neck forces at CFC 1000).
#: * ``lumbar_force`` 600 — project choice following aircraft-seat practice for the
#:   14 CFR 25.562 lumbar load (FAA AC 25.562-1B / SAE AS8049 data processing);
#:   J211-1 Appendix E lists lumbar forces at CFC 1000.
#: * ``pelvis_acceleration`` and ``seat_acceleration`` 1000 — SAE J211-1 Appendix E
#:   (pelvis accelerations); using it for the seat pan is a project choice. The DRI
#:   model (52.9 rad/s, 8.4 Hz) is insensitive to any of the four classes.
#: * ``spine_acceleration`` 180 — SAE J211-1 Appendix E (thoracic spine accelerations).
#: * ``vehicle_acceleration`` 60 — SAE J211-1 Appendix E (vehicle structure, total
#:   vehicle comparison / collision simulation input); used for the base (cab floor).
#: * ``belt_force`` 60 — SAE J211-1 Appendix E (seat-belt loads).
CHANNEL_CFC: dict[str, int] = {
    "head_acceleration": 1000,
    "neck_force": 600,
    "lumbar_force": 600,
    "pelvis_acceleration": 1000,
    "seat_acceleration": 1000,
    "spine_acceleration": 180,
    "vehicle_acceleration": 60,
    "belt_force": 60,
}

Startup = Literal["mirror", "none"]


def _check_cfc(cfc: Any) -> int:
    try:
        c = int(cfc)
        ok = c == cfc and c in CFC_CLASSES
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise InputError(f"cfc must be one of {', '.join(map(str, CFC_CLASSES))}, got {cfc!r}")
    return c


def _check_fs(fs: Any, cfc: int) -> float:
    f = finite("sample rate fs [Hz]", fs, minimum=0.0, strict=True)
    need = MIN_FS_PER_CFC * cfc
    if f < need * (1.0 - 1e-9):  # 1/1e-4 s is 9999.999... Hz, which is 10 kHz
        raise InputError(
            f"sample rate fs [Hz] must be >= {MIN_FS_PER_CFC:g} x CFC = {need:g} Hz for CFC {cfc} "
            f"(SAE J211-1 minimum sample rate), got {f:g} Hz"
        )
    return f


def cfc_coefficients(cfc: int, fs: float) -> tuple[float, float, float, float, float]:
    """The J211-1 Appendix C coefficients ``(a0, a1, a2, b1, b2)`` for class ``cfc`` at ``fs`` [Hz].

    The recursion is ``y_n = a0 x_n + a1 x_{n-1} + a2 x_{n-2} + b1 y_{n-1} + b2 y_{n-2}``
    (note the J211 sign of ``b1, b2``: in ``scipy.signal`` form ``b = [a0, a1, a2]``,
    ``a = [1, -b1, -b2]``).
    """
    c = _check_cfc(cfc)
    f = _check_fs(fs, c)
    T = 1.0 / f
    wd = 2.0 * math.pi * c * DESIGN_FACTOR
    wa = math.sin(wd * T / 2.0) / math.cos(wd * T / 2.0)
    r2 = math.sqrt(2.0)
    den = 1.0 + r2 * wa + wa * wa
    a0 = wa * wa / den
    b1 = -2.0 * (wa * wa - 1.0) / den
    b2 = (-1.0 + r2 * wa - wa * wa) / den
    return a0, 2.0 * a0, a0, b1, b2


def _ba(cfc: int, fs: float) -> tuple[np.ndarray, np.ndarray]:
    a0, a1, a2, b1, b2 = cfc_coefficients(cfc, fs)
    return np.array([a0, a1, a2]), np.array([1.0, -b1, -b2])


def pad_length(cfc: int, fs: float) -> int:
    """Samples of ``"mirror"`` padding at each end: ``PAD_TIME_CONSTANTS`` time constants.

    The time constant is ``-1/ln r`` samples with ``r = sqrt(-b2)`` the pole radius of the
    2-pole filter (about ``0.108 fs / CFC``).
    """
    *_, b2 = cfc_coefficients(cfc, fs)
    r = math.sqrt(-b2)
    return int(math.ceil(PAD_TIME_CONSTANTS * (-1.0 / math.log(r))))


def _pass(b: np.ndarray, a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """One pass of the recursion, starting in steady state at ``x[0]`` (DC gain is 1)."""
    zi = _signal.lfilter_zi(b, a) * x[0]
    y, _ = _signal.lfilter(b, a, x, zi=zi)
    return y


def cfc_filter(signal: Any, fs: float, cfc: int, *, startup: Startup = "mirror") -> np.ndarray:
    """Filter ``signal`` with the phaseless SAE J211-1 CFC filter.

    Parameters
    ----------
    signal : array
        Uniformly sampled channel, any unit (the output has the same unit), at least 3
        samples.
    fs : float
        Sample rate [Hz], ``>= 10 * cfc`` (J211-1 minimum).
    cfc : int
        Channel frequency class: 60, 180, 600 or 1000.
    startup : "mirror" or "none"
        Start-up handling at both ends (see the module docstring).

    Returns
    -------
    numpy.ndarray
        The filtered channel, same length.

    References
    ----------
    SAE J211-1, Instrumentation for Impact Test — Part 1: Electronic Instrumentation,
    Appendix C (the filter), Table 1 (CFC corridors).
    """
    x = series("signal", signal, min_samples=3)
    b, a = _ba(cfc, fs)
    if startup == "mirror":
        m = min(pad_length(cfc, fs), x.size - 1)
        head = 2.0 * x[0] - x[m:0:-1]
        tail = 2.0 * x[-1] - x[-2:-m - 2:-1]
        xp = np.concatenate([head, x, tail])
        y = _pass(b, a, xp)
        y = _pass(b, a, y[::-1])[::-1]
        return y[m:m + x.size].copy()
    if startup == "none":
        y = _pass(b, a, x)
        return _pass(b, a, y[::-1])[::-1].copy()
    raise InputError(f"startup must be 'mirror' or 'none', got {startup!r}")


def sample_rate(time: Any, *, rtol: float = 1e-6) -> float:
    """Sample rate [Hz] of a uniformly sampled time column [s].

    Raises :class:`InputError` when the steps differ by more than ``rtol`` (relative) from
    their mean: the CFC filter needs uniform sampling.
    """
    t = series("time [s]", time, min_samples=2)
    t = time_column(t, t.size, "sampling")
    dt = np.diff(t)
    mean = (t[-1] - t[0]) / (t.size - 1)
    if np.max(np.abs(dt - mean)) > rtol * mean:
        raise InputError(
            "time [s] must be uniformly sampled for the CFC filter; resample the record first"
        )
    return 1.0 / mean


def default_cfc(channel: str) -> int:
    """Default channel class of ``channel`` (a key of :data:`CHANNEL_CFC`)."""
    try:
        return CHANNEL_CFC[channel]
    except KeyError:
        raise InputError(f"channel must be one of {', '.join(CHANNEL_CFC)}, got {channel!r}") from None


def filter_channel(
    signal: Any,
    fs: float,
    channel: str,
    *,
    cfc: int | None = None,
    enabled: bool = True,
    startup: Startup = "mirror",
) -> np.ndarray:
    """Apply the channel-class default filter of ``channel`` (crash practice before criteria).

    Parameters
    ----------
    signal, fs, startup
        As :func:`cfc_filter`.
    channel : str
        Channel kind, a key of :data:`CHANNEL_CFC` (e.g. ``"head_acceleration"``).
    cfc : int or None
        Override the default class; ``None`` uses ``CHANNEL_CFC[channel]``.
    enabled : bool
        ``False`` returns the signal unfiltered (validated, as a new float array).

    Returns
    -------
    numpy.ndarray
        The filtered (or copied) channel.
    """
    c = default_cfc(channel) if cfc is None else _check_cfc(cfc)
    if not enabled:
        return series("signal", signal, min_samples=3).copy()
    return cfc_filter(signal, fs, c, startup=startup)
