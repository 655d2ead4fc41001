# doc/doc.mk: the report, $(B)/report.pdf.  Included by the top-level
# Makefile after analysis/analysis.mk, whose ANALYSES (chapter order),
# ANALYSIS_PRODUCTS (figures, values fragments) it uses.
#
# The analyses are woven together, as one noweb document, into
# $(B)/doc/chapters.tex (noweave -n -index), so that a chunk defined in one
# file and used in another is cross-referenced: first the chapters in
# registration order (findings first), then analysis/appendices.nw (it says
# \appendix), then each kind of appendix (analysis/appendix-KIND.nw and the
# analyses' parts analysis/KIND-NAME.nw, in chapter order), and last
# analysis/support.nw, the drivers' shared header.  Weaving is cheap and
# writes the file only when its text changes (cpif), so changing one
# analysis re-runs only that analysis's driver and figures, and LaTeX.
# doc/report.tex (title, contents, values, the chapters, chunk and
# identifier indexes) is compiled by latexmk inside $(B)/doc, so nothing is
# written to the source tree.  TeX finds the figures and the values
# fragments (NAME-values.tex, all \input by $(B)/doc/values.tex before the
# first chapter, since the findings quote every chapter's numbers) through
# TEXINPUTS, one directory per analysis.

SS_DOC := $(B)/doc
REPORT := $(B)/report.pdf
REPORT_MAIN := $(filter-out support,$(ANALYSES))
REPORT_NW := $(REPORT_MAIN:%=analysis/%.nw) analysis/appendices.nw \
    $(foreach k,$(APPENDIX_KINDS),analysis/appendix-$(k).nw \
        $(foreach a,$(ANALYSES),$(wildcard analysis/$(k)-$(a).nw))) \
    analysis/support.nw
REPORT_VALUES := $(foreach a,$(ANALYSES),$(if $($(a)_RUN),$(a)))
ss_empty :=
ss_space := $(ss_empty) $(ss_empty)
REPORT_TEXINPUTS := .:$(abspath doc):$(subst $(ss_space),:,$(strip \
    $(foreach a,$(ANALYSES),$(abspath $(SS_AN)/$(a))))):

# The chunk and identifier indexes of all chapters together: noweb.sty's
# externalindex option reads report.nwi, which noindex sorts from report.aux;
# latexmk runs it as a custom dependency whenever the .aux changes.
REPORT_NOINDEX := add_cus_dep("aux", "nwi", 0, "noindex"); \
    sub noindex { return system("noindex", "$$_[0].tex"); }

report: $(REPORT)

$(SS_DOC)/chapters.tex: $(REPORT_NW) | $(B)/.deps-report
	@mkdir -p $(@D)
	noweave -n -index $(REPORT_NW) >$@.woven
	@cpif $@ <$@.woven && rm -f $@.woven && touch $@

# The list of values fragments changes only with the registrations.
$(SS_DOC)/values.tex: analysis/analysis.mk
	@mkdir -p $(@D)
	printf '\\input{%s-values}\n' $(REPORT_VALUES) >$@

$(REPORT): doc/report.tex $(SS_DOC)/chapters.tex $(SS_DOC)/values.tex \
    $(ANALYSIS_PRODUCTS) | $(B)/.deps-report
	cd $(SS_DOC) && \
	    TEXINPUTS=$(REPORT_TEXINPUTS) \
	    latexmk -pdf -interaction=nonstopmode -halt-on-error -silent \
	    -e '$(REPORT_NOINDEX)' $(abspath doc/report.tex) >latexmk.out 2>&1 || \
	    { cat latexmk.out; tail -n 40 report.log; exit 1; }
	cp $(SS_DOC)/report.pdf $@
