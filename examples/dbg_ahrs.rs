use attitude::ahrs::{Ahrs, AhrsConfig};
use attitude::scalar::I8F24;
use attitude::Real;
fn main() {
    let rows: Vec<Vec<f64>> = std::io::stdin().lines().skip(1).take(20).map(|l| l.unwrap().split(',').map(|x| x.parse().unwrap_or(f64::NAN)).collect()).collect();
    let mut f = Ahrs::<I8F24>::new(&AhrsConfig::default()).unwrap();
    let mut g = Ahrs::<f64>::new(&AhrsConfig::default()).unwrap();
    for r in rows {
        let c = |i: usize| [I8F24::from_f64(r[i]), I8F24::from_f64(r[i+1]), I8F24::from_f64(r[i+2])];
        let st = f.update_6d(c(1), c(4), I8F24::from_f64(0.0035)).unwrap();
        let st2 = g.update_6d([r[1],r[2],r[3]], [r[4],r[5],r[6]], 0.0035).unwrap();
        println!("{:?} {:?} | {:?} {:?}", st.acc_rejected, f.quaternion_6d(), st2.acc_rejected, g.quaternion_6d());
    }
}
