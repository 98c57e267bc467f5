use uavplan::scenario;
fn main() {
    let s = scenario::resolve("static-1").unwrap();
    let field = s.static_field();
    let g = s.goal;
    for k in 0..720 {
        let a = std::f64::consts::TAU * f64::from(k) / 720.0;
        let p = g.center_m + g.radius_m * uavplan::geometry::Vec2::new(a.cos(), a.sin());
        if !(0..field.len()).any(|j| field.shape(j).contains(p)) {
            println!("uncovered at {} deg: {:?}", f64::from(k) / 2.0, p / 1000.0);
        }
    }
}
