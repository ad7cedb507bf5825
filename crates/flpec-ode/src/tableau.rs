//! Coefficients of the methods.

/// Dormand-Prince 5(4), Hairer, Norsett & Wanner I (1993), II.5 Table 5.2, with the dense output
/// coefficients of `dopri5.f` (ibid. II.6, eq. (6.12)).
pub(crate) mod dp5 {
    pub const C2: f64 = 1.0 / 5.0;
    pub const C3: f64 = 3.0 / 10.0;
    pub const C4: f64 = 4.0 / 5.0;
    pub const C5: f64 = 8.0 / 9.0;
    pub const A21: f64 = 1.0 / 5.0;
    pub const A31: f64 = 3.0 / 40.0;
    pub const A32: f64 = 9.0 / 40.0;
    pub const A41: f64 = 44.0 / 45.0;
    pub const A42: f64 = -56.0 / 15.0;
    pub const A43: f64 = 32.0 / 9.0;
    pub const A51: f64 = 19372.0 / 6561.0;
    pub const A52: f64 = -25360.0 / 2187.0;
    pub const A53: f64 = 64448.0 / 6561.0;
    pub const A54: f64 = -212.0 / 729.0;
    pub const A61: f64 = 9017.0 / 3168.0;
    pub const A62: f64 = -355.0 / 33.0;
    pub const A63: f64 = 46732.0 / 5247.0;
    pub const A64: f64 = 49.0 / 176.0;
    pub const A65: f64 = -5103.0 / 18656.0;
    pub const A71: f64 = 35.0 / 384.0;
    pub const A73: f64 = 500.0 / 1113.0;
    pub const A74: f64 = 125.0 / 192.0;
    pub const A75: f64 = -2187.0 / 6784.0;
    pub const A76: f64 = 11.0 / 84.0;
    /// Error estimate `b - b_hat`.
    pub const E1: f64 = 71.0 / 57600.0;
    pub const E3: f64 = -71.0 / 16695.0;
    pub const E4: f64 = 71.0 / 1920.0;
    pub const E5: f64 = -17253.0 / 339200.0;
    pub const E6: f64 = 22.0 / 525.0;
    pub const E7: f64 = -1.0 / 40.0;
    /// Dense output.
    pub const D1: f64 = -12715105075.0 / 11282082432.0;
    pub const D3: f64 = 87487479700.0 / 32700410799.0;
    pub const D4: f64 = -10690763975.0 / 1880347072.0;
    pub const D5: f64 = 701980252875.0 / 199316789632.0;
    pub const D6: f64 = -1453857185.0 / 822651844.0;
    pub const D7: f64 = 69997945.0 / 29380423.0;
}

/// Rodas4, Hairer & Wanner II (1996), VI.4, in the transformed form of `rodas.f` (METH = 1):
/// stage `i` solves `(I/(h gamma) - J) k_i = f(t + c_i h, y + sum_j a_ij k_j)
/// + sum_j (c_ij / h) k_j + h d_i df/dt`; the embedded solution is `y + sum a_5j k_j + k_5`,
/// the solution adds `k_6`, and `k_6` is the error estimate.
#[allow(clippy::excessive_precision)] // transcribed digit for digit from rodas.f
pub(crate) mod rodas4 {
    pub const GAMMA: f64 = 0.25;
    pub const C2: f64 = 0.386;
    pub const C3: f64 = 0.21;
    pub const C4: f64 = 0.63;
    pub const D1: f64 = 0.25;
    pub const D2: f64 = -0.1043;
    pub const D3: f64 = 0.1035;
    pub const D4: f64 = -0.3620000000000023e-01;
    pub const A21: f64 = 0.1544000000000000e+01;
    pub const A31: f64 = 0.9466785280815826e+00;
    pub const A32: f64 = 0.2557011698983284e+00;
    pub const A41: f64 = 0.3314825187068521e+01;
    pub const A42: f64 = 0.2896124015972201e+01;
    pub const A43: f64 = 0.9986419139977817e+00;
    pub const A51: f64 = 0.1221224509226641e+01;
    pub const A52: f64 = 0.6019134481288629e+01;
    pub const A53: f64 = 0.1253708332932087e+02;
    pub const A54: f64 = -0.6878860361058950e+00;
    pub const C21: f64 = -0.5668800000000000e+01;
    pub const C31: f64 = -0.2430093356833875e+01;
    pub const C32: f64 = -0.2063599157091915e+00;
    pub const C41: f64 = -0.1073529058151375e+00;
    pub const C42: f64 = -0.9594562251023355e+01;
    pub const C43: f64 = -0.2047028614809616e+02;
    pub const C51: f64 = 0.7496443313967647e+01;
    pub const C52: f64 = -0.1024680431464352e+02;
    pub const C53: f64 = -0.3399990352819905e+02;
    pub const C54: f64 = 0.1170890893206160e+02;
    pub const C61: f64 = 0.8083246795921522e+01;
    pub const C62: f64 = -0.7981132988064893e+01;
    pub const C63: f64 = -0.3152159432874371e+02;
    pub const C64: f64 = 0.1631930543123136e+02;
    pub const C65: f64 = -0.6058818238834054e+01;
    /// Dense output: `y(t0 + s h) = (1 - s) y0 + s (y1 + (1 - s) (q1 + s q2))`,
    /// `q1 = sum D2j k_j`, `q2 = sum D3j k_j`.
    pub const D21: f64 = 0.1012623508344586e+02;
    pub const D22: f64 = -0.7487995877610167e+01;
    pub const D23: f64 = -0.3480091861555747e+02;
    pub const D24: f64 = -0.7992771707568823e+01;
    pub const D25: f64 = 0.1025137723295662e+01;
    pub const D31: f64 = -0.6762803392801253e+00;
    pub const D32: f64 = 0.6087714651680015e+01;
    pub const D33: f64 = 0.1643084320892478e+02;
    pub const D34: f64 = 0.2476722511418386e+02;
    pub const D35: f64 = -0.6594389125716872e+01;
}

/// Rodas5 (RODAS5(4) of Di Marzo, 1993: G. A. Di Marzo, "RODAS5(4) -- Méthodes de Rosenbrock
/// d'ordre 5(4) adaptées aux problèmes différentiels-algébriques", mémoire de diplôme,
/// Université de Genève), in the transformed form of `rodas.f` like [`rodas4`]: stage `i`
/// solves `(I/(h gamma) - J) k_i = f(t + c_i h, y + sum_j a_ij k_j) + sum_j (c_ij / h) k_j +
/// h d_i df/dt`. Stiffly accurate: `c_6 = c_7 = c_8 = 1` and `d_6 = d_7 = d_8 = 0`; the
/// arguments of stages 7 and 8 are those of stage 6 plus `k_6`, then plus `k_7` (the latter
/// is the embedded order-4 solution), the solution adds `k_8`, and `k_8` is the error
/// estimate.
///
/// Coefficients transcribed digit for digit from OrdinaryDiffEq.jl
/// (`lib/OrdinaryDiffEqRosenbrock/src/rosenbrock_tableaus.jl`, `Rodas5Tableau`: `A`, `C`,
/// `gamma`, `c`, `d`; the same values in its older coefficient-by-coefficient form
/// `a21..a65`, `C21..C87`). The dense output is its interpolation matrix `H` (`h21..h48`),
/// the 4th-order continuous extension for Rodas5 constructed by G. Steinebach
/// (OrdinaryDiffEq.jl pull request 1607, 2022, "New method Rodas5P and new fourth order
/// dense output Rodas5"). Its stage vectors are defined as here (`W = I/(h gamma) - J`,
/// `k_i = W \ (...)`), so `H` applies to them unchanged.
#[allow(clippy::excessive_precision)] // transcribed digit for digit
pub(crate) mod rodas5 {
    pub const GAMMA: f64 = 0.19;
    pub const C2: f64 = 0.38;
    pub const C3: f64 = 0.3878509998321533;
    pub const C4: f64 = 0.4839718937873840;
    pub const C5: f64 = 0.4570477008819580;
    pub const D1: f64 = GAMMA;
    pub const D2: f64 = -0.1823079225333714636;
    pub const D3: f64 = -0.319231832186874912;
    pub const D4: f64 = 0.3449828624725343;
    pub const D5: f64 = -0.377417564392089818;
    pub const A21: f64 = 2.0;
    pub const A31: f64 = 3.040894194418781;
    pub const A32: f64 = 1.041747909077569;
    pub const A41: f64 = 2.576417536461461;
    pub const A42: f64 = 1.622083060776640;
    pub const A43: f64 = -0.9089668560264532;
    pub const A51: f64 = 2.760842080225597;
    pub const A52: f64 = 1.446624659844071;
    pub const A53: f64 = -0.3036980084553738;
    pub const A54: f64 = 0.2877498600325443;
    pub const A61: f64 = -14.09640773051259;
    pub const A62: f64 = 6.925207756232704;
    pub const A63: f64 = -41.47510893210728;
    pub const A64: f64 = 2.343771018586405;
    pub const A65: f64 = 24.13215229196062;
    pub const C21: f64 = -10.31323885133993;
    pub const C31: f64 = -21.04823117650003;
    pub const C32: f64 = -7.234992135176716;
    pub const C41: f64 = 32.22751541853323;
    pub const C42: f64 = -4.943732386540191;
    pub const C43: f64 = 19.44922031041879;
    pub const C51: f64 = -20.69865579590063;
    pub const C52: f64 = -8.816374604402768;
    pub const C53: f64 = 1.260436877740897;
    pub const C54: f64 = -0.7495647613787146;
    pub const C61: f64 = -46.22004352711257;
    pub const C62: f64 = -17.49534862857472;
    pub const C63: f64 = -289.6389582892057;
    pub const C64: f64 = 93.60855400400906;
    pub const C65: f64 = 318.3822534212147;
    pub const C71: f64 = 34.20013733472935;
    pub const C72: f64 = -14.15535402717690;
    pub const C73: f64 = 57.82335640988400;
    pub const C74: f64 = 25.83362985412365;
    pub const C75: f64 = 1.408950972071624;
    pub const C76: f64 = -6.551835421242162;
    pub const C81: f64 = 42.57076742291101;
    pub const C82: f64 = -13.80770672017997;
    pub const C83: f64 = 93.98938432427124;
    pub const C84: f64 = 18.77919633714503;
    pub const C85: f64 = -31.58359187223370;
    pub const C86: f64 = -6.685968952921985;
    pub const C87: f64 = -5.810979938412932;
    /// Dense output (OrdinaryDiffEq.jl's `H`, rows 1 to 3; its `h21..h48`):
    /// `y(t0 + s h) = (1 - s) y0 + s (y1 + (1 - s) (q1 + s (q2 + s q3)))`,
    /// `q1 = sum D2j k_j`, `q2 = sum D3j k_j`, `q3 = sum D4j k_j`, `j = 1..8`.
    pub const D21: f64 = 27.354592673333357;
    pub const D22: f64 = -6.925207756232857;
    pub const D23: f64 = 26.40037733258859;
    pub const D24: f64 = 0.5635230501052979;
    pub const D25: f64 = -4.699151156849391;
    pub const D26: f64 = -1.6008677469422725;
    pub const D27: f64 = -1.5306074446748028;
    pub const D28: f64 = -1.3929872940716344;
    pub const D31: f64 = 44.19024239501722;
    pub const D32: f64 = 1.3677947663381929e-13;
    pub const D33: f64 = 202.93261852171622;
    pub const D34: f64 = -35.5669339789154;
    pub const D35: f64 = -181.91095152160645;
    pub const D36: f64 = 3.4116351403665033;
    pub const D37: f64 = 2.5793540257308067;
    pub const D38: f64 = 2.2435122582734066;
    pub const D41: f64 = -44.0988150021747;
    pub const D42: f64 = -5.755396159656812e-13;
    pub const D43: f64 = -181.26175034586677;
    pub const D44: f64 = 56.99302194811676;
    pub const D45: f64 = 183.21182741427398;
    pub const D46: f64 = -7.480257918273637;
    pub const D47: f64 = -5.792426076169686;
    pub const D48: f64 = -5.32503859794143;
}
