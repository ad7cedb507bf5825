//! Every quantity in plain words: the component of the device it belongs to, what it is (with
//! the paper's symbol and its unit), and the scenario sections that govern the component.
//!
//! A run that stops part-way names the quantity that went non-physical with these
//! ([`crate::plant::PlantError::Solver`]), so that the message reads "the expansion chamber's
//! gas mass (m_e, kg) became non-finite" rather than "non-finite derivative 4"; the state's
//! internal name follows in parentheses for experts. Every state of every layout, every trace
//! output and every event function has one (tested over each index).

/// A component of the device as its user knows it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Component {
    /// In words, with its article: `"the expansion chamber"`.
    pub name: &'static str,
    /// The scenario sections whose keys govern it: `"[piston], [exhaust_valve]"`.
    pub sections: &'static str,
}

/// The components that own states, outputs or event functions.
pub mod component {
    use super::Component;

    /// Chamber c: filled by the injector and breathe-in, where the charge burns.
    pub const COMBUSTION_CHAMBER: Component = Component {
        name: "the combustion chamber",
        sections: "[combustion_chamber], [injector], [supply], [breathe_in]",
    };
    /// The heat release of the burning charge.
    pub const COMBUSTION: Component = Component {
        name: "the combustion",
        sections: "[combustion]",
    };
    /// The latched valve between chambers c and e.
    pub const COMBUSTION_VALVE: Component = Component {
        name: "the combustion valve",
        sections: "[combustion_valve]",
    };
    /// Chamber e, above the liquid piston.
    pub const EXPANSION_CHAMBER: Component = Component {
        name: "the expansion chamber",
        sections: "[piston], [combustion_valve], [exhaust_valve]",
    };
    /// Chamber p, below the liquid piston.
    pub const PUMP_CHAMBER: Component = Component {
        name: "the pump chamber",
        sections: "[pump], [piston]",
    };
    /// The liquid piston.
    pub const PISTON: Component = Component {
        name: "the liquid piston",
        sections: "[piston]",
    };
    /// The solenoid-driven exhaust valve of chamber e.
    pub const EXHAUST_VALVE: Component = Component {
        name: "the exhaust valve",
        sections: "[exhaust_valve]",
    };
    /// The finite reservoir and its loads.
    pub const RESERVOIR: Component = Component {
        name: "the reservoir",
        sections: "[reservoir], [[loads]]",
    };
    /// The pump's check valves and the injector's flows (trace outputs only).
    pub const FLOWS: Component = Component {
        name: "the flows",
        sections: "[injector], [breathe_in], [pump], [flow]",
    };
    /// The bookkeeping integrals that close the balances.
    pub const BALANCES: Component = Component {
        name: "the balance bookkeeping",
        sections: "[simulation] (rtol, atol)",
    };
}

/// A quantity in plain words.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Quantity {
    /// The component it belongs to.
    pub component: Component,
    /// What it is, with the paper's symbol and the unit: `"gas mass (m_e, kg)"`.
    pub what: &'static str,
}

impl Quantity {
    /// A quantity of `component`.
    pub const fn of(component: Component, what: &'static str) -> Quantity {
        Quantity { component, what }
    }
}

impl core::fmt::Display for Quantity {
    /// `"the expansion chamber's gas mass (m_e, kg)"`.
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}'s {}", self.component.name, self.what)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::layout::Layout;
    use crate::engine::OutputId;
    use crate::{Configuration, Engine, PlantParams};
    use flpec_ode::System;

    const CONFIGURATIONS: [Configuration; 3] = [
        Configuration::Chamber,
        Configuration::OpenChamber,
        Configuration::Device,
    ];

    fn plain(q: &Quantity) {
        let s = q.to_string();
        assert!(s.starts_with("the "), "{s}");
        // Words first; symbols and keys only inside the parentheses.
        let words = q.what.split('(').next().unwrap();
        assert!(
            !words.contains('_') && !q.component.name.contains('_'),
            "{s}"
        );
        assert!(
            q.what.contains('(') && q.what.ends_with(')'),
            "symbol, unit: {s}"
        );
        assert!(q.component.sections.starts_with('['), "{s}");
    }

    #[test]
    fn every_state_of_every_layout_is_described() {
        for c in CONFIGURATIONS {
            for reservoir in [false, true] {
                let l = Layout::with_reservoir(c, reservoir);
                assert_eq!(l.quantities.len(), l.dimension, "{c:?}");
                assert_eq!(l.names.len(), l.dimension, "{c:?}");
                for q in &l.quantities {
                    plain(q);
                }
                // No two states read the same.
                for (i, a) in l.quantities.iter().enumerate() {
                    for b in &l.quantities[i + 1..] {
                        assert_ne!(a.to_string(), b.to_string(), "{c:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_states_read_as_their_parts() {
        let l = Layout::new(Configuration::Device);
        let at = |name: &str| {
            let i = l.names.iter().position(|n| *n == name).unwrap();
            l.quantities[i].to_string()
        };
        assert_eq!(at("me_kg"), "the expansion chamber's gas mass (m_e, kg)");
        assert_eq!(
            at("ve_dot_m3_per_s"),
            "the liquid piston's volume rate (expansion chamber volume rate V_e', m^3/s)"
        );
        assert_eq!(at("xev_m"), "the exhaust valve's lift (x_ev, m)");
        assert_eq!(
            at("uc_j"),
            "the combustion chamber's gas internal energy (U_c, J)"
        );
    }

    #[test]
    fn every_output_and_event_function_is_described() {
        for o in OutputId::ALL.into_iter().chain(OutputId::RESERVOIR) {
            plain(&o.quantity());
        }
        for c in CONFIGURATIONS {
            let e = Engine::new(PlantParams::default(), c).unwrap();
            for i in 0..e.event_count() {
                let q = e.event_quantity(i).expect("every event function");
                plain(&q);
            }
            assert!(e.event_quantity(e.event_count()).is_none());
        }
    }
}
