//! The operator switches a recipe may set (`physics { NAME = on|off|auto }`), plain values
//! shared by the recipe (`lang::recipe`) and the compiler's physics rule (`compile::physics`),
//! which turns them into the plan's `Physics` list.

/// `on`, `off` or `auto` for one operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Switch {
    #[default]
    Auto,
    On,
    Off,
}

/// What a recipe asks of the operators that can be chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Choice {
    pub convection: Switch,
    pub radiation: Switch,
    pub evaporation: Switch,
    pub latent_heat: Switch,
    pub phase_tracking: Switch,
    pub mechanics: Switch,
}
