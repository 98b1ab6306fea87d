//! Measurements on kernel state: melt pool dimensions (`melt_pool`), cooling rate
//! (`cooling_rate`, paper eq 24), the energy ledger (`energy`), and isotherm location along
//! lines with the shape functions (`line`), and the pool's extents carried to the moved body
//! when mechanics is on (`deformed`). Everything goes through the
//! `Discretization`/`ShapeEvaluator` interfaces, so it works on any point set. SI units.

pub mod cooling_rate;
pub mod deformed;
pub mod energy;
pub mod line;
pub mod melt_pool;
pub mod section;
