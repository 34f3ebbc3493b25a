-- grain: the best baseline (chosen on validation) of each horizon. params: none
-- materialized: query
select horizon, baseline
from fct_best_baselines
