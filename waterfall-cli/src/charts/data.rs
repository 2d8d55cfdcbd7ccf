//! The measured tables the validation charts plot, copied unchanged into `assets/validation/`
//! (see its README for the citations).

const KO_FRONT: &str =
    include_str!("../../assets/validation/dam_break_koshizuka_oka_1996_surge_front.csv");
const KO_HEIGHT: &str =
    include_str!("../../assets/validation/dam_break_koshizuka_oka_1996_column_height.csv");

/// Koshizuka & Oka (1996) surge front: `(dataset id, T = t √(2g/L), Z = x_front/L)`.
pub fn ko_front() -> Vec<(String, f64, f64)> {
    KO_FRONT
        .lines()
        .skip(1)
        .filter_map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            Some((
                c.first()?.trim().to_string(),
                c.get(1)?.trim().parse().ok()?,
                c.get(2)?.trim().parse().ok()?,
            ))
        })
        .collect()
}

/// Koshizuka & Oka (1996) column height: `(T = t √(2g/L), H = h/(2L))`.
pub fn ko_height() -> Vec<(f64, f64)> {
    KO_HEIGHT
        .lines()
        .skip(1)
        .filter_map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            Some((
                c.first()?.trim().parse().ok()?,
                c.get(1)?.trim().parse().ok()?,
            ))
        })
        .collect()
}
