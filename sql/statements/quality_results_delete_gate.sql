-- grain: removes one gate's rows of quality_results, before they are written again. params: $gate
-- materialized: statement
delete from quality_results where gate = $gate
