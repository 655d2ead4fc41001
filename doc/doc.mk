# doc/doc.mk: the report, $(B)/report.pdf.  Included by the top-level
# Makefile after analysis/analysis.mk, whose ANALYSES (chapter order),
# ANALYSIS_PRODUCTS (figures, values fragments) it uses.
#
# Each analysis/NAME.nw is woven (noweave -n -delay -index) to
# $(B)/doc/NAME.tex; $(B)/doc/chapters.tex \inputs them in registration
# order; doc/report.tex (title, abstract, the chapters, chunk and identifier
# indexes) is compiled by latexmk inside $(B)/doc, so nothing is written to
# the source tree.  TeX finds the figures and values fragments through
# TEXINPUTS, one directory per analysis.

SS_DOC := $(B)/doc
REPORT := $(B)/report.pdf
REPORT_WOVEN := $(ANALYSES:%=$(SS_DOC)/%.tex)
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

$(REPORT_WOVEN): $(SS_DOC)/%.tex: analysis/%.nw | $(B)/.deps-report
	@mkdir -p $(@D)
	noweave -n -delay -index $< >$@

# The list of chapters changes only with the registrations.
$(SS_DOC)/chapters.tex: analysis/analysis.mk
	@mkdir -p $(@D)
	printf '\\input{%s}\n' $(ANALYSES) >$@

$(REPORT): doc/report.tex $(SS_DOC)/chapters.tex $(REPORT_WOVEN) \
    $(ANALYSIS_PRODUCTS) | $(B)/.deps-report
	cd $(SS_DOC) && \
	    TEXINPUTS=$(REPORT_TEXINPUTS) \
	    latexmk -pdf -interaction=nonstopmode -halt-on-error -silent \
	    -e '$(REPORT_NOINDEX)' $(abspath doc/report.tex) >latexmk.out 2>&1 || \
	    { cat latexmk.out; tail -n 40 report.log; exit 1; }
	cp $(SS_DOC)/report.pdf $@
