"""History1 written in Python: the same decisions as forage's built-in ``history1``.

A robot estimates each task's demand as the share of that task's colour among the pucks in
its history, then takes the task with the highest estimate minus threshold. Scores within
1e-12 of the best count as tied; a tie that includes the robot's current task keeps it, any
other goes to the lowest task index. With the variant's default uniform weights and
deterministic response this reproduces the built-in's results exactly:

    import forage
    from history1 import History1
    python = forage.run("fig3", runs=2, policies={"History1": History1()})
    builtin = forage.run("fig3", runs=2)
    assert python.summary_json == builtin.summary_json
"""

import forage

TIE = 1e-12


class History1:
    def decide(self, observation: forage.Observation) -> int:
        history = observation.history
        if not history:
            return observation.task
        thresholds = observation.thresholds
        counts = [0.0] * len(thresholds)
        for task in history:
            counts[task] += 1.0
        n = float(len(history))
        score = [count / n - theta for count, theta in zip(counts, thresholds)]
        best = 0
        for task in range(1, len(score)):
            if score[task] > score[best] + TIE:
                best = task
        if abs(score[observation.task] - score[best]) <= TIE:
            return observation.task
        return best
