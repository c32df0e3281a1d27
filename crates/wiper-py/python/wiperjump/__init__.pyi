import os
from typing import Any, Optional, Union

import pandas
import polars
import pyarrow

Spec = Union[dict, str, os.PathLike]
RESULTS_VERSION: int
__version__: str

class WiperJumpError(OSError): ...

def params() -> list[dict[str, Any]]: ...
def columns() -> list[dict[str, str]]: ...
def units() -> dict[str, str]: ...
def simulate(*, t_end: Optional[float] = ..., cycles: Optional[float] = ..., after_jump: str = ...,
             method: Optional[str] = ..., rtol: Optional[float] = ..., atol: Optional[float] = ...,
             profile: Optional[list[tuple[float, float]]] = ..., solver: Optional[dict[str, Any]] = ...,
             contact: Union[str, dict[str, Any], None] = ...,
             m0: float = ...,
             m1: float = ...,
             m2: float = ...,
             i1: float = ...,
             i2: float = ...,
             l0: float = ...,
             l1: float = ...,
             l2: float = ...,
             l_g1: float = ...,
             l_g2: float = ...,
             k0: float = ...,
             k11: float = ...,
             k12: float = ...,
             k2: float = ...,
             c0: float = ...,
             c1: float = ...,
             c2: float = ...,
             amplitude: float = ...,
             omega: float = ...,
             h_d: float = ...,
             A: float = ...,
             B: float = ...,
             E: float = ...,
             beta1: float = ...,
             beta2: float = ...,
             theta0_deg: float = ...,
             theta_c_deg: float = ...,
             theta0_swing_deg: float = ...,
             restitution: float = ...,
             contact_stiffness: float = ...,
             contact_damping_ratio: float = ...,
             contact_exponent: float = ...,
             contact_dissipation: float = ...) -> dict[str, Any]:
    """One run from the static equilibrium; its summary as `sweep simulate` prints it.

    Parameters (unit; Table 1 default; range):
    m0: kg; 0.0101; [1.01e-4, 1.01]. Mass of the head (kg, default 1.01e-2).
    m1: kg; 6.4e-05; [6.4e-7, 0.0064]. Mass of the first link, the neck (kg, default 6.4e-5).
    m2: kg; 1.16e-05; [1.16e-7, 0.00116]. Mass of the second link, the lip (kg, default 1.16e-5).
    i1: kg m^2; 6.8e-11; [6.8e-13, 6.8e-9]. Moment of inertia of the first link about its centre of gravity (kg m², default 6.8e-11).
    i2: kg m^2; 2.8e-12; [2.8e-14, 2.8e-10]. Moment of inertia of the second link about its centre of gravity (kg m², default 2.8e-12).
    l0: m; 0.02; [2e-4, 2]. Original length of the head spring (m, default 2e-2).
    l1: m; 0.00315; [3.15e-5, 0.315]. Length of the first link (m, default 3.15e-3).
    l2: m; 0.00153; [1.53e-5, 0.153]. Length of the second link (m, default 1.53e-3).
    l_g1: m; 0.00137; [1.37e-5, 0.137]. Distance from the top of the first link to its centre of gravity, l_s1 in Table 1 (m, default 1.37e-3).
    l_g2: m; 0.000764; [7.64e-6, 0.0764]. Distance from the top of the second link to its centre of gravity, l_s2 in Table 1 (m, default 7.64e-4).
    k0: N/m; 39.2; [0.392, 3920]. Spring constant of the head (N/m, default 39.2).
    k11: N m/rad; 0.00071; [7.1e-6, 0.071]. Rotation stiffness of the first link without shoulder contact (N m/rad, default 7.1e-4).
    k12: N m/rad; 0.0213; [2.13e-4, 2.13]. Rotation stiffness of the first link with shoulder contact (N m/rad, default 2.13e-2).
    k2: N m/rad; 0.0014; [1.4e-5, 0.14]. Rotation stiffness of the second link (N m/rad, default 1.4e-3).
    c0: N s/m; 0.082; [8.2e-4, 8.2]. Damping of the head (N s/m, default 8.2e-2).
    c1: N m s/rad; 1.825e-07; [1.825e-9, 1.825e-5]. Damping of the first link (N m s/rad, default 1.825e-7).
    c2: N m s/rad; 5.451e-08; [5.451e-10, 5.451e-6]. Damping of the second link (N m s/rad, default 5.451e-8).
    amplitude: m; 0.05; [5e-4, 5]. Amplitude a of the holder motion y = a(1 - cos ωt), Eq. A14 (m, default 5e-2).
    omega: rad/s; 2.5132741228718345; [0.0251327412287183, 251.327412287183]. Angular frequency ω of the holder motion (rad/s, default 2π/2.5).
    h_d: m; 0.005; [1e-5, 0.5]. Initial compression of the head spring (m, default 5e-3); must be below l0.
    A: 1; 0.4; (0, 2]. Friction law Eq. 8: μ_d = A exp(-B|v̇3|) + E, μ_max = A + E (dimensionless, default 0.4).
    B: s/m; 5.0; [0.01, 1000]. Friction law Eq. 8: decay rate of μ_d with sliding speed (s/m, default 5).
    E: 1; 0.2; (0, 2]. Friction law Eq. 8: high-speed limit of μ_d (dimensionless, default 0.2).
    beta1: 1; 0.01; [1e-4, 10]. Baumgarte damping β1 of Eq. 47, in the paper's dimensionless time (Eq. 17) (1, default 0.01).
    beta2: 1; 0.01; [1e-4, 10]. Baumgarte stiffness β2 of Eq. 47, in the paper's dimensionless time (Eq. 17) (1, default 0.01).
    theta0_deg: deg; 0.0; [-60, 60]. Attack angle θ0 between the blade's plane and the glass normal (degrees, default 0).
    theta_c_deg: deg; 20.0; [1, 60]. Angle θ_c of θ+θ0 at which the shoulder touches the head, Eq. 1 (degrees, default 20; not in the paper).
    theta0_swing_deg: deg; 0.0; [-120, 120]. Change of the attack angle along the stroke: θ0(y) = θ0 + swing · y/(2a), y the holder position, so θ0 + swing at the far end (degrees, default 0: constant; not in the paper, MODEL.md "An attack angle along the stroke").
    restitution: 1; 0.0; [0, 1]. Coefficient of restitution e of the tip at an impact on rigid glass, energetic: the rebound returns e² of the normal work of compression (1, default 0: a rubber lip that does not bounce; only with `after_jump: continue` and `contact` rigid; MODEL.md "Landing").
    contact_stiffness: N/m^n; 20000.0; [100, 1e10]. Stiffness k of a compliant lip (N/m for kelvin_voigt, N/m^n for hunt_crossley; default 2e4: the tip sinks 9.8 µm under Table 1's preload k0 h_d = 0.196 N; MODEL.md "A compliant lip").
    contact_damping_ratio: 1; 0.15; [0, 100]. Damping ratio ζ of a Kelvin-Voigt lip, N = k δ + 2 ζ √(k m) δ̇, m the tip's effective normal mass (1, default 0.15: half the loss factor 0.3 of wiper rubber; also stiff_limit's impacts).
    contact_exponent: 1; 1.5; [1, 3]. Exponent n of a Hunt-Crossley lip, N = k δ^n (1 + d δ̇) (1, default 1.5: Hertz's).
    contact_dissipation: s/m; 2.0; [0, 1000]. Dissipation d of a Hunt-Crossley lip (s/m, default 2: restitution ≈ 1 − 2 d v/3 = 0.93 at 5 cm/s).
    """
def trace(*, dt: float = ..., t_end: Optional[float] = ..., cycles: Optional[float] = ...,
          after_jump: str = ..., method: Optional[str] = ..., rtol: Optional[float] = ...,
          atol: Optional[float] = ..., profile: Optional[list[tuple[float, float]]] = ...,
          solver: Optional[dict[str, Any]] = ..., contact: Union[str, dict[str, Any], None] = ...,
          m0: float = ...,
          m1: float = ...,
          m2: float = ...,
          i1: float = ...,
          i2: float = ...,
          l0: float = ...,
          l1: float = ...,
          l2: float = ...,
          l_g1: float = ...,
          l_g2: float = ...,
          k0: float = ...,
          k11: float = ...,
          k12: float = ...,
          k2: float = ...,
          c0: float = ...,
          c1: float = ...,
          c2: float = ...,
          amplitude: float = ...,
          omega: float = ...,
          h_d: float = ...,
          A: float = ...,
          B: float = ...,
          E: float = ...,
          beta1: float = ...,
          beta2: float = ...,
          theta0_deg: float = ...,
          theta_c_deg: float = ...,
          theta0_swing_deg: float = ...,
          restitution: float = ...,
          contact_stiffness: float = ...,
          contact_damping_ratio: float = ...,
          contact_exponent: float = ...,
          contact_dissipation: float = ...) -> pyarrow.Table:
    """One run's trace as a pyarrow.Table (a point every `dt` seconds and at every event);
    parameters as `simulate`'s."""
def run(spec: Spec, out: Union[str, os.PathLike, None] = ..., *, jobs: Optional[int] = ...,
        shard: Optional[str] = ..., resume: Optional[bool] = ..., force: bool = ...) -> str: ...
def boundary(spec: Spec, out: Union[str, os.PathLike, None] = ..., *, jobs: Optional[int] = ...,
             shard: Optional[str] = ..., resume: Optional[bool] = ..., force: bool = ...) -> str: ...
def status(out: Union[str, os.PathLike]) -> dict[str, Any]: ...
def summary(out: Union[str, os.PathLike], outputs: Union[str, tuple[str, ...]] = ...) -> list[dict[str, Any]]: ...
def report(out: Union[str, os.PathLike], to: Union[str, os.PathLike, None] = ...) -> str: ...
def load(out: Union[str, os.PathLike], *, frame: str = ...) -> tuple[Union[polars.DataFrame, pandas.DataFrame], dict[str, Any]]: ...
