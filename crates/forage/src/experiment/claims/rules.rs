//! The rule of every check whose condition is not plain from its text, written out for the
//! report beside the checks. Each sentence describes the condition the check's code computes;
//! the two are kept side by side so that a change of one shows in review as a change of both.

use super::{FAR_MORE, MATCH, TENS_OF_TIMES};

/// The rules of experiment `id`'s checks, as one paragraph; `None` when every check says its
/// rule in its own text.
pub fn rules(id: &str) -> Option<String> {
    let text = match id {
        "fig3" => format!(
            "\"Steady\": for each method, the mean pucks foraged in each of the three phases lie within ±25 % of \
             that method's mean over the phases. \"Forages most\" compares the mean total pucks; \"switches less\" \
             the mean total switches; \"far more\" asks the mean of Ratio to be at least {FAR_MORE}× History1's."
        ),
        "fig4" => "A robot's red share is its red pucks over all runs ÷ all its pucks over all runs (robots are \
                   numbered by rising red threshold, so robots 0–1 have the lowest). \"Alike\" compares the sd over \
                   robots of that share."
            .to_string(),
        "fig5" => format!(
            "After each change of demand (two in fig3's schedule), on the mean curve over runs of the red-robot \
             share: the *convergence time* is the number of steps until the curve first comes within {MATCH} of the \
             new red puck share (the whole phase when it never does); the *overshoot* is the largest excursion of \
             the curve past the new share, in the direction of the change (0 when it never passes it); the \
             *half-way time* is the number of steps until the curve first covers half the way from the old share to \
             the new one. Each is averaged over the changes. \"Matches\" means a share error below {MATCH}."
        ),
        "fig6" => format!(
            "\"Most accurate\" compares share errors; \"more red\" the mean red pucks foraged; \"tens of times\" asks \
             the mean switches of Stochastic to be at least {TENS_OF_TIMES}× History2's."
        ),
        "fig7" => format!(
            "At each red share, the spread of a measure is the largest method's mean ÷ the smallest's − 1; \"about \
             equal\" asks the largest spread over the red shares to be at most 10 %, that is, each method's mean \
             at most 1.1 × every other method's at every red share (one comparison per pair and share). The switch \
             orderings compare mean switches at every red share; \"≫\" asks Ratio's mean to be at least {FAR_MORE}× History1's at \
             every red share."
        ),
        "fig8" => format!(
            "\"More accurate\": the share error averaged over the three longest history lengths is below the one \
             averaged over the three shortest. \"Fewer switches\": the mean switches fall from each length to the \
             next (one comparison per step of L). \"Converges more slowly\": the convergence time (steps until the mean curve over runs first \
             comes within {MATCH} of a new demand, averaged over the changes) of History2 at L = 20 is above \
             History1's."
        ),
        "fig10" => format!(
            "\"Responds faster\" compares convergence times: the steps until the mean curve over runs first comes \
             within {MATCH} of a new demand, averaged over the changes."
        ),
        "fig11" => "Switches are the mean total over runs at each vision period. \"More frequent sensing means more \
                    switches\" asks each method to switch more at the shortest period than at the longest. \"More \
                    robust to the period\" compares, for each method, the factor by which its mean switches fall from \
                    the shortest period to the longest (switches at the shortest ÷ switches at the longest): a \
                    smaller factor means the switching depends less on the period, so the claim holds when the \
                    factors of History1 and of History2 are both below Ratio's."
            .to_string(),
        "fig12" => {
            "\"Drifts to green first, then to red\", on History1's mean curve over runs of the red-robot share: \
                    its lowest point within the first third of the run is below 0.4, and it rises later by more than \
                    0.1 above that low."
                .to_string()
        }
        "fig13" => format!(
            "\"Slightly less accurate\": the sum of History1's and History2's share errors with random thresholds is \
             above the sum with fig3's even thresholds (the same schedule and seed). \"Far below Ratio's\" asks \
             Ratio's mean switches to be at least {FAR_MORE}× History1's."
        ),
        "fig14" => format!(
            "All variants run one phase at 30 % red pucks. With the ±30° camera, the robot share is the red-robot \
             share of the second half of the run (mean over runs), which must lie within {MATCH} of 0.3, and the \
             foraged red share (mean red pucks ÷ mean pucks) must be below 0.3. \"Less accurate\" compares share \
             errors; \"slower\" compares the steps until the mean curve over runs first comes within {MATCH} of 0.3 \
             (the ±10° camera must take more steps than the ±30° one; both must hold). \"Triple density restores \
             accuracy\" asks the share error of the ±10° camera with 150 pucks to be below that of the ±10° camera \
             with 50."
        ),
        "switch-cost" => "The *loss* of a method is 1 − (mean pucks at the longest pause ÷ mean pucks at no pause). \
                          A threshold model \"loses fewer pucks\" when both its loss is below Ratio's and its mean \
                          pucks at the longest pause are above Ratio's."
            .to_string(),
        _ => return None,
    };
    Some(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every experiment whose checks need a rule has one, and fig11's says which factor it
    /// compares.
    #[test]
    fn the_rules_are_stated() {
        for id in ["fig5", "fig8", "fig11", "fig14", "switch-cost"] {
            assert!(rules(id).is_some(), "{id} has no rule");
        }
        assert!(rules("fig11").unwrap().contains("shortest ÷ switches at the longest"));
    }
}
