//! Boundary fluxes on the surface quadrature points of the box faces, one file per flux:
//! the moving Gaussian laser (paper eq 19), convection (eq 20), radiation (eq 21),
//! evaporation (docs/method.md section 13) and fixed-temperature faces (docs/method.md
//! section 5). Adiabatic faces need nothing. Fluxes in W/m^2, energies in J.

pub mod convection;
pub mod erf;
pub mod evaporation;
pub mod fixed_temperature;
pub mod gaussian_laser;
pub mod radiation;
