-- grain: removes one stage's rows of quality_counts, before they are written again. params: $stage
-- materialized: statement
delete from quality_counts where stage = $stage
