//! The terminal-point references of a campaign: one per distinct (onboard vehicle, nominal entry,
//! initial bank, target) among its design points, computed once and shared by every case
//! (and every dispersion) of that design point. A pure function of the spec, so a resumed or
//! sharded run computes the same tables; the store also writes them out
//! (`guidance-reference.parquet`) for the analyst.

use std::collections::HashMap;

use rayon::prelude::*;

use super::expand::{ExpandedCase, Expansion};
use super::progress::Cancel;
use super::spec::CampaignSpec;
use crate::dynamics::entry::Planet;
use crate::guidance::geo::central_angle;
use crate::guidance::terminal_point::ReferenceError;
use crate::guidance::{GuidanceLaw, GuidanceSettings, ReferenceInputs, TerminalPointReference};
use crate::physics::atmosphere::standard_table;

/// The references, and which one each design point flies.
#[derive(Debug, Default)]
pub struct References {
    /// Distinct references, in order of their first design point.
    pub tables: Vec<Reference>,
    /// Index into `tables` of each (vehicle, design point), vehicle-major.
    of_point: Vec<u32>,
    per_vehicle: u64,
}

/// One reference and the first design point that flies it.
#[derive(Debug)]
pub struct Reference {
    pub vehicle_index: u16,
    pub design_index: u64,
    pub table: Result<TerminalPointReference, ReferenceError>,
}

/// What a reference depends on, bit for bit: the onboard vehicle, the nominal entry state,
/// the initial bank and the target's range from the entry point.
type Key = [u64; 12];

fn key(x: &ExpandedCase) -> Key {
    let v = &x.onboard_vehicle;
    let e = &x.nominal_entry;
    let t = x.target.expect("a guided case has a target");
    let range = central_angle(
        e.latitude_rad,
        e.longitude_rad,
        t.latitude_rad,
        t.longitude_rad,
    );
    [
        v.mass_kg,
        v.reference_area_m2,
        v.c_d,
        v.c_l,
        v.drogue.deploy_mach,
        v.drogue.cd_area_m2,
        v.main.deploy_mach,
        e.altitude_m,
        e.velocity_m_s,
        e.gamma_rad,
        x.case.bank_rad,
        range,
    ]
    .map(f64::to_bits)
}

impl References {
    /// The references of `spec`'s design points when one of its laws is the terminal-point law (None:
    /// `cancel` was set before they were all built).
    pub fn build(spec: &CampaignSpec, exp: &Expansion<'_>, cancel: &Cancel) -> Option<Self> {
        let settings = spec.guidance.settings;
        let planet = Planet::earth(spec.kernel.rotating_earth);
        Self::assemble(spec, exp, |cases, firsts| {
            compute_references(cases, firsts, &settings, planet, cancel)
        })
    }

    /// The references of `spec`'s design points from `stored`, tables computed before (by
    /// [`References::build`], then written and read back), one per distinct reference in
    /// order with the (vehicle index, design index) of its first design point. None when they
    /// are not this campaign's: another count, or other design points.
    pub(crate) fn from_stored(
        spec: &CampaignSpec,
        exp: &Expansion<'_>,
        stored: Vec<(u16, u64, ReferenceTable)>,
    ) -> Option<Self> {
        Self::assemble(spec, exp, |cases, firsts| {
            let same = stored.len() == firsts.len()
                && stored.iter().zip(firsts).all(|((v, d, _), &i)| {
                    (*v, *d) == (cases[i].inputs.vehicle_index, cases[i].inputs.design_index)
                });
            same.then(|| stored.into_iter().map(|(_, _, t)| t).collect())
        })
    }

    /// The design points of `spec`, their distinct references, and `tables` (given the
    /// design points and the first of each reference) for the tables.
    fn assemble(
        spec: &CampaignSpec,
        exp: &Expansion<'_>,
        tables: impl FnOnce(&[ExpandedCase], &[usize]) -> Option<Vec<ReferenceTable>>,
    ) -> Option<Self> {
        if !spec
            .guidance
            .law
            .as_slice()
            .contains(&GuidanceLaw::TerminalPoint)
        {
            return Some(Self::default());
        }
        let per_vehicle = exp.cases_per_vehicle();
        let points = exp.cases_per_law();
        // Design points are the cases of the first law (the draws do not enter a reference).
        let cases: Vec<ExpandedCase> = (0..points).into_par_iter().map(|id| exp.case(id)).collect();
        let (firsts, of_point) = distinct_references(&cases);
        let built = tables(&cases, &firsts)?;
        let tables = firsts
            .iter()
            .zip(built)
            .map(|(&i, table)| Reference {
                vehicle_index: cases[i].inputs.vehicle_index,
                design_index: cases[i].inputs.design_index,
                table,
            })
            .collect();
        Some(Self {
            tables,
            of_point,
            per_vehicle,
        })
    }

    /// The reference of `x`'s design point (None: it could not be computed).
    pub fn of(&self, x: &ExpandedCase) -> Option<&TerminalPointReference> {
        let point = u64::from(x.inputs.vehicle_index) * self.per_vehicle + x.inputs.design_index;
        let i = *self.of_point.get(point as usize)?;
        self.tables[i as usize].table.as_ref().ok()
    }
}

/// A reference, or why it could not be computed.
pub(crate) type ReferenceTable = Result<TerminalPointReference, ReferenceError>;

/// What [`shared_references`] gives: (index of its first case, table) per reference, and
/// the reference of each case.
pub type Shared = (Vec<(usize, ReferenceTable)>, Vec<u32>);

/// The terminal-point references of guided `cases`, one per distinct key (onboard vehicle, nominal
/// entry, initial bank, target range), computed in parallel (None: `cancel` was set before
/// every reference was built).
pub fn shared_references(
    cases: &[ExpandedCase],
    settings: &GuidanceSettings,
    planet: Planet,
    cancel: &Cancel,
) -> Option<Shared> {
    let (firsts, of_case) = distinct_references(cases);
    let tables = compute_references(cases, &firsts, settings, planet, cancel)?;
    Some((firsts.into_iter().zip(tables).collect(), of_case))
}

/// How many distinct references `exp`'s design points need (nothing is computed).
pub(crate) fn count_references(exp: &Expansion<'_>) -> u64 {
    let cases: Vec<ExpandedCase> = (0..exp.cases_per_law())
        .into_par_iter()
        .map(|id| exp.case(id))
        .filter(|x| x.target.is_some())
        .collect();
    distinct_references(&cases).0.len() as u64
}

/// The reference of the one case `x` of `spec` (it depends on `x`'s design point alone: the
/// table a campaign shares among that point's cases).
pub(crate) fn reference_of_case(spec: &CampaignSpec, x: &ExpandedCase) -> ReferenceTable {
    let planet = Planet::earth(spec.kernel.rotating_earth);
    let one = std::slice::from_ref(x);
    let mut t = compute_references(
        one,
        &[0],
        &spec.guidance.settings,
        planet,
        &Cancel::default(),
    )
    .expect("a cancel nobody holds is never set");
    t.pop().expect("one reference asked for")
}

/// The first case of each distinct reference among `cases`, and the reference of each case.
fn distinct_references(cases: &[ExpandedCase]) -> (Vec<usize>, Vec<u32>) {
    let mut index: HashMap<Key, u32> = HashMap::new();
    let mut firsts = Vec::new();
    let of_case = cases
        .iter()
        .enumerate()
        .map(|(i, x)| {
            *index.entry(key(x)).or_insert_with(|| {
                firsts.push(i);
                (firsts.len() - 1) as u32
            })
        })
        .collect();
    (firsts, of_case)
}

/// The reference of each case `firsts` points to, in parallel (None: `cancel` was set
/// before they were all built; it is looked at before each).
fn compute_references(
    cases: &[ExpandedCase],
    firsts: &[usize],
    settings: &GuidanceSettings,
    planet: Planet,
    cancel: &Cancel,
) -> Option<Vec<ReferenceTable>> {
    firsts
        .par_iter()
        .map(|&i| {
            if cancel.is_cancelled() {
                return None;
            }
            let x = &cases[i];
            let target = x.target.expect("a guided case has a target");
            let table = ReferenceInputs::for_target(
                &x.onboard_vehicle,
                &x.nominal_entry,
                x.case.bank_rad,
                &target,
                settings,
                planet,
                standard_table(),
            )
            .build();
            Some(table)
        })
        .collect()
}
