// TEMPORARY, not committed: stands in for the lead's table v3 API until main has it.
pub struct GoalInfo {
    pub part: Option<u8>,
}
pub trait PlanShim {
    fn goal_info(&self, g: u16) -> Option<GoalInfo>;
    fn part_name(&self, p: u8) -> Option<&str>;
}
impl PlanShim for gwn_runtime::Plan<'_> {
    fn goal_info(&self, _g: u16) -> Option<GoalInfo> {
        None
    }
    fn part_name(&self, _p: u8) -> Option<&str> {
        None
    }
}
