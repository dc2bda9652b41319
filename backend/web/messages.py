"""The message catalogue of the scripts: one dict per language, embedded in every page.

The keys are what frontend/src/i18n.js looks up; the values go through Django's gettext,
so the Japanese lives in one place (locale/ja/LC_MESSAGES/django.po) for templates and
scripts alike. `{name}` placeholders are filled in by the script.
"""

from __future__ import annotations

from typing import Any

from django.utils.translation import gettext_lazy as _

MESSAGES = {
    # Buyo-fu terms
    "term.symbol": _("Buyo-fu symbol"),
    "term.primitive": _("motion primitive"),
    "term.boundary": _("boundary"),
    "part.HD": _("head"),
    "part.BD": _("torso"),
    "part.RAM": _("right arm"),
    "part.LAM": _("left arm"),
    "part.LG": _("legs"),
    "case.1": _("case 1: deceleration → constant speed"),
    "case.2": _("case 2: constant speed → acceleration"),
    "case.3": _("case 3: deceleration → acceleration"),
    "case.4": _("case 4: rotation extremum"),
    "case.5": _("case 5: speed minimum"),
    "case.6": _("case 6: rest onset"),
    "case.7": _("case 7: rest offset"),
    "case.0": _("manual"),
    # library
    "library.empty": _("No captures match these filters."),
    "library.minOverMax": _("The shortest duration is longer than the longest: nothing can match."),
    "library.count": _("Captures: {n}"),
    "library.page": _("page {page} of {pages}"),
    "library.untitled": _("(untitled)"),
    "library.noPerformer": _("performer unknown"),
    "library.noGenre": _("no genre"),
    "card.performer": _("Performer"),
    "card.genre": _("Genre"),
    "card.duration": _("Duration"),
    # upload
    "upload.chosen": _("Chosen: {name} ({size})"),
    "upload.noFile": _("Choose a motion file first."),
    "upload.sending": _("Uploading… {pct} %"),
    "upload.reading": _("Upload done; the server is reading the file…"),
    "upload.queued": _("Segmentation queued…"),
    "upload.running": _("Segmenting… {pct} %"),
    "upload.succeeded": _("Done."),
    "upload.failed": _("The run failed: {error}"),
    "upload.open": _("Open the capture"),
    # player
    "player.play": _("Play"),
    "player.pause": _("Pause"),
    "player.frame": _("frame {frame} / {last}"),
    "player.loading": _("Loading motion…"),
    "player.noWebgl": _("This browser cannot draw WebGL; the 3-D player is unavailable."),
    # capture
    "capture.notFound": _("This capture does not exist or is private: sign in to see your own."),
    "capture.signIn": _("Sign in"),
    "capture.loadError": _("Could not load the capture: {error}"),
    "lane.unavailable": _("not available: {reason}"),
    "run.notes": _("Notes on this run ({n})"),
    "lane.block": _("{part} primitive {index}: {start} – {end} s ({duration} s)"),
    "lane.tick": _("boundary at {time} s (frame {frame}); {cases}"),
    "lane.filled": _("in a short gap of missing samples that was filled in: less certain"),
    "legend.filled": _("hatched: in a filled gap"),
    "lane.select": _("Select this part: [ and ] jump to its boundaries; its limbs are highlighted"),
    "ruler.loopHint": _("Drag here for a loop range"),
    "ruler.frames": _("frames"),
    "ruler.valueText": _("{from} s to {to} s shown"),
    # runs
    "status.queued": _("queued"),
    "status.running": _("running"),
    "status.succeeded": _("succeeded"),
    "status.failed": _("failed"),
    "status.canceled": _("canceled"),
    "runs.none": _("No runs yet."),
    "runs.manual": _("manual"),
    "runs.started": _("Run started."),
    "runs.progress": _("{status} {pct} %"),
    "runs.current": _("shown"),
    "runs.show": _("Show"),
    "runs.noCurves": _("This run has no feature curves (manual run or not finished)."),
    "runs.waiting": _("Waiting for the run to finish…"),
    "compare.pick": _("Choose two runs to compare."),
    "compare.summary": _(
        "{part}: {added} added, {removed} removed, {shifted} shifted, {same} same"
    ),
    "compare.added": _("added"),
    "compare.removed": _("removed"),
    "compare.shifted": _("shifted"),
    # edit
    "edit.saved": _("Saved as manual run {id}."),
    "edit.nothing": _("Nothing to save: start editing from a run."),
    "edit.help": _(
        "Drag a boundary tick to move it; double-click a lane to add one at that time; "
        "with a tick focused, ← and → move it one frame a press and Delete removes it. "
        "Unsaved corrections are kept in this browser until you save or discard them."
    ),
    "edit.selected": _("Selected boundary: {part} at {time} s (frame {frame})"),
    # score
    "score.none": _("Save a manual run to score runs against it."),
    "score.unavailable": _("not scored: {reason}"),
    # capture page: corrections kept, runs told apart (cap-edit)
    "edit.tooShort": _(
        "Refused: {part} would get a primitive {start}–{end} s of {duration} s, shorter "
        "than the method's minimum of {min} s."
    ),
    "edit.leave": _(
        "You have unsaved boundary corrections. Leave this page? They stay in this browser "
        "and come back when you return."
    ),
    "edit.discardConfirm": _("Discard your unsaved boundary corrections?"),
    "edit.draftRestored": _(
        "Restored your unsaved correction from {when} UTC (started from run {run}). "
        "Save it as a manual run, or discard it."
    ),
    "edit.draftRestoredNow": _("Your unsaved correction is back."),
    "edit.draftKept": _("Another run is shown: your unsaved correction is kept in this browser."),
    "edit.draftRestore": _("Restore it"),
    "edit.draftDiscard": _("Discard the correction"),
    "edit.draftDiscarded": _("The unsaved correction was discarded."),
    "runs.defaults": _("default parameters"),
    "runs.hand": _("by hand"),
    "runs.thrDFrames": _("= {frames} frames at the paper's 30 fps"),
    "runs.rename": _("Name…"),
    "runs.labelFor": _("Name of run {run}"),
    "runs.labelSave": _("Save name"),
    "runs.labelCancel": _("Cancel"),
    "runs.labelSaved": _("Run name saved."),
    "units.share": _("share"),
    "compare.same": _("same"),
    "compare.tableCaption": _("Runs A and B side by side"),
    "compare.what": _("What"),
    "compare.runA": _("Run A"),
    "compare.runB": _("Run B"),
    "compare.label": _("Name"),
    "compare.method": _("Method"),
    "compare.differs": _("A and B differ"),
    "compare.sameParams": _("Both runs use the method's default parameters."),
    "compare.countsHead": _("Primitives per part (count)"),
    "compare.countsCaption": _("Boundaries of B against A, per part (count)"),
    "compare.part": _("Part"),
    "compare.meanShift": _("mean |shift| (s)"),
    "compare.unavailable.A": _("not available in run A"),
    "compare.unavailable.B": _("not available in run B"),
    "compare.unavailable.both": _("not available in either run"),
    "compare.listFor": _("List for {part} ({n})"),
    "score.part": _("Part"),
    "score.legend": _("What the columns mean"),
    "score.caption": _("{run} against {against} (tolerance ±{tol} s)"),
    "score.head.p": _(
        "Precision: the share of this run's boundaries that match a manual one within the "
        "tolerance (0–1)"
    ),
    "score.head.r": _(
        "Recall: the share of the manual boundaries this run matches within the tolerance (0–1)"
    ),
    "score.head.f1": _("F1: the harmonic mean of precision and recall (0–1)"),
    "score.head.offset": _(
        "Δ s: the mean signed offset of matched boundaries, this run minus manual, in seconds"
    ),
    "score.head.cn": _(
        "C_n %: the paper's correct-detection rate, the share of manual boundaries with a "
        "detection within the tolerance, in percent"
    ),
    "score.head.en": _(
        "E_n s: the paper's error, the mean distance from a manual boundary to its nearest "
        "detection, in seconds (computed in 30 fps frames as the paper does)"
    ),
    # marker mapping (C3D captures)
    "role.head": _("head"),
    "role.chest": _("chest"),
    "role.root": _("waist (root)"),
    "role.right_hand": _("right hand"),
    "role.left_hand": _("left hand"),
    "role.right_foot": _("right foot"),
    "role.left_foot": _("left foot"),
    "role.right_shoulder": _("right shoulder"),
    "role.right_elbow": _("right elbow"),
    "role.left_shoulder": _("left shoulder"),
    "role.left_elbow": _("left elbow"),
    "role.right_knee": _("right knee"),
    "role.left_knee": _("left knee"),
    "role.neck": _("neck"),
    "role.right_hip": _("right hip"),
    "role.left_hip": _("left hip"),
    "markers.add": _("add a marker…"),
    "markers.addTo": _("Add a marker to {role}"),
    "markers.remove": _("Take {label} away from {role}"),
    "markers.coverage": _("Parts with markers: {have}. Still without: {missing}."),
    "markers.coverageAll": _("All five parts have markers."),
    "markers.sourceInferred": _(
        "No shipped marker map fits: the map was inferred from the labels, as listed below."
    ),
    "markers.sourceMap": _("Read with the marker map {name} ({source})."),
    "markers.sourceNone": _("No marker label names a body part: map the markers here."),
    "markers.unused": _("unused"),
    "markers.kind.given": _("given with the upload"),
    "markers.kind.default": _("shipped with the archive"),
    "markers.kind.inferred": _("inferred from the labels"),
    "markers.kind.none": _("none"),
    "markers.defaultName": _("capture map"),
    "markers.madeInBrowser": _("mapped in the browser"),
    "markers.applying": _("Saving the map and starting a run…"),
    "markers.applied": _("Map saved; the run is going. The page reloads when it is done."),
    "markers.nameFirst": _("Give the map a name first."),
    "markers.savedNamed": _("Saved as the named map {name}."),
    # archives (export, import)
    "archives.noCaptures": _("No captures you may read yet."),
    "archives.pickFirst": _("Select at least one capture."),
    "archives.noFile": _("Choose an archive (.zip) or an ELAN file (.eaf) first."),
    "archives.eafNeedsCapture": _("An ELAN file imports as a manual run: choose its capture."),
    "archives.exportQueued": _("Export queued…"),
    "archives.exportRunning": _("Exporting… {pct} %"),
    "archives.exportDone": _(
        "Done: {size}, {captures} captures, {runs} runs, {primitives} primitives, {symbols} symbols."
    ),
    "archives.failed": _("Failed: {error}"),
    "archives.canceled": _("Canceled."),
    "archives.sending": _("Uploading… {pct} %"),
    "archives.importQueued": _("Import queued…"),
    "archives.importRunning": _("Importing… {pct} %"),
    "archives.nothingAdded": _("Done: nothing added, every record of the archive is here already."),
    "archives.added": _(
        "Done: added {captures} captures, {runs} runs, {primitives} primitives, {symbols} symbols."
    ),
    "archives.addedRun": _("Done: added the manual run {run}."),
    "archives.export": _("export"),
    "archives.import": _("import of {name}"),
    "archives.job": _("{kind}, {when}: {status}"),
    "archives.download": _("download"),
    "archives.none": _("None yet."),
    # notations (舞踊譜)
    "notation.laneOf": _("lane of the {part}"),
    "notation.unknown": _("unknown"),
    "notation.primitive": _("primitive"),
    "notation.itemSpan": _("frames {start} to {end}, {length} frames ({seconds} s)"),
    "notation.stretch": _("Drag to stretch"),
    "notation.refused": _("{code} cannot be placed: {why}"),
    "notation.wrongLane": _("{code} is a symbol of the {part}: drop it on that lane."),
    "notation.occupied": _("That place on the lane is taken."),
    "notation.unsaved": _("Unsaved changes"),
    "notation.saving": _("Saving…"),
    "notation.saved": _("Saved."),
    "notation.generating": _("Generating the motion…"),
    "notation.transcribing": _("Transcribing…"),
    "notation.generated": _("Generated: {frames} frames (0 to {last}), {seconds} s."),
    "notation.nothingToPlay": _("Place a symbol on a lane to generate motion."),
    "notation.onlyUnknown": _(
        "Nothing to play: the {n} items are unknown (no symbol matched their movement). Replace them with symbols from the library, or confirm symbols for these primitives first."
    ),
    "notation.noRotations": _("no joint rotations (C3D)"),
    "notation.symbolCount": _("Symbols: {n}"),
    "notation.noSymbols": _("No symbols yet: confirm symbols on the symbol pages first."),
    "notation.notFound": _("This notation does not exist, or it is private."),
    "notation.loadError": _("The notation could not be loaded: {error}"),
    "notation.by": _("by {owner}"),
    "notation.draftOf": _("draft transcribed from a capture: {n} placed, {unknown} unknown"),
    "notation.readOnly": _("read only"),
    "notation.listTitle": _("Notations (舞踊譜)"),
    "notation.listEmpty": _("No notations yet."),
    "notation.newTitle": _("Untitled notation"),
    "notation.items": _("{n} items"),
    # symbols: the suggestion gallery, a symbol page, the primitive library (sym-web)
    "clip.label": _("Clip: {what}"),
    "clip.loadError": _("Could not load the motion: {error}"),
    "clip.play": _("Play"),
    "clip.playAlone": _("Play alone"),
    "gallery.byCurator": _("set by the curator"),
    "clusterMethod.threshold": _("grouping movements closer than a set distance"),
    "clusterMethod.agglomerative": _("grouping movements, the number of groups chosen by fit"),
    "clusterMethod.hdbscan": _("density clustering (HDBSCAN)"),
    "gallery.byMethod": _("chosen by the method"),
    "gallery.cluster": _("Cluster {n}"),
    "gallery.code": _("Code"),
    "gallery.codeAuto": _("automatic"),
    "gallery.confirm": _("Confirm as symbol"),
    "gallery.confirmed": _("Confirmed: the cluster is a symbol now."),
    "gallery.count": _("{n} primitives"),
    "gallery.err.changedElsewhere": _(
        "These clusters were changed in another window: they are shown as saved there. Make the change again."
    ),
    "gallery.err.chooseMove": _("Tick the primitives to move first."),
    "gallery.err.chooseSplit": _("Tick the primitives to split off first."),
    "gallery.err.confirmed": _("This cluster is a symbol already: change it as a symbol."),
    "gallery.err.mergeSelf": _("Choose another cluster to merge with."),
    "gallery.err.moveSelf": _("Choose another cluster to move to."),
    "gallery.err.noCluster": _("There is no cluster {key} (any more)."),
    "gallery.err.noise": _("These primitives join no cluster: move them into one first."),
    "gallery.err.splitAll": _("A split keeps members on both sides: leave at least one unticked."),
    "gallery.exemplar": _("exemplar"),
    "gallery.isSymbol": _("confirmed symbol"),
    "gallery.merge": _("Merge"),
    "gallery.mergeDone": _("Merged."),
    "gallery.mergeWith": _("Merge with"),
    "gallery.move": _("Move ticked"),
    "gallery.moveDone": _("Moved."),
    "gallery.moveTo": _("to"),
    "gallery.noise": _("Joined no cluster"),
    "gallery.namesSaved": _(
        "The names are saved with the cluster; they are the symbol's when you confirm it."
    ),
    "gallery.nameRefused": _("Not saved: the reason is under the field."),
    "gallery.rename": _("Rename"),
    "gallery.renamed": _("Renamed."),
    "gallery.resetAsk": _(
        "Undo every change to the clusters not yet confirmed and show the method's suggestion again? Confirmed symbols stay."
    ),
    "gallery.resetDone": _("Back to the method's suggestion."),
    "gallery.saved": _(
        "Your changes to these clusters are saved ({when}, {who}); the method's suggestion is kept."
    ),
    "gallery.showAll": _("Show all {n}"),
    "gallery.showFewer": _("Show fewer"),
    "gallery.split": _("Split ticked off"),
    "gallery.splitSymbol": _("Split ticked into a new symbol"),
    "gallery.splitDone": _("Split."),
    "gallery.summary": _(
        "{part}: {n} symbols suggested ({chosen}) by {method}; {clusters} clusters, {confirmed} confirmed."
    ),
    "gallery.titleEn": _("Title (English)"),
    "gallery.titleJa": _("Title (Japanese)"),
    "gallery.unedited": _(
        "The method's suggestion, not changed yet; your changes are saved as you make them."
    ),
    "gallery.working": _("Working…"),
    "history.confirmed": _("confirmed from a suggestion ({n} members)"),
    "history.created": _("created ({n} members)"),
    "history.deleted": _("deleted"),
    "history.edited": _("edited: {changes}"),
    "history.member_added": _("{n} members added"),
    "history.member_removed": _("{n} members removed"),
    "history.merged": _("{other} merged into this one ({n} members)"),
    "history.splitFrom": _("split off {other} with {n} members"),
    "history.mergedInto": _("merged into {other}"),
    "history.movedOut": _("{n} members moved to another symbol"),
    "history.other": _("{kind}"),
    "history.renamed": _("renamed: {changes}"),
    "history.split": _("split: {n} members to {other}"),
    "lib.badDuration": _("A duration is a number of seconds, 0 or more."),
    "lib.badGenre": _("A genre is a code such as 1.6."),
    "lib.count": _("Primitives: {n}"),
    "lib.empty": _("No primitives match these filters."),
    "lib.minAboveMax": _("The minimum duration is above the maximum."),
    "lib.noTitle": _("(no title yet)"),
    "lib.noSymbols": _("No symbols yet: confirm some from suggestions."),
    "lib.noSymbolsFound": _("No symbol's code or title contains “{q}”."),
    "lib.playMembers": _("Play members"),
    "lib.playingOne": _("Playing (looped): {what}"),
    "lib.playingSymbol": _("{title}: member {i} of {n}, {what}"),
    "lib.pausedOne": _("Paused: {what}"),
    "lib.pausedSymbol": _("Paused: {title}, member {i} of {n}, {what}"),
    "lib.showPrimitives": _("Show its primitives"),
    "lib.similar": _("Similar"),
    "lib.symbolMeta": _("{part} · {n} members"),
    "lib.symbolsCount": _("Symbols: {n} (showing {shown})"),
    "similar.distance": _("distance {d}"),
    "similar.error": _("Could not load similar primitives: {error}"),
    "similar.heading": _("Similar primitives"),
    "similar.loading": _("Loading…"),
    "similar.none": _("No similar primitives (the primitive may be the only one of its part)."),
    "similar.of": _("Nearest first, to {what}"),
    "similar.part": _("Part"),
    "similar.pick": _("Choose a primitive to see the ones most like it."),
    "similar.playOne": _("Play similar primitive {n}"),
    "similar.thisOne": _("this primitive"),
    "suggest.canceled": _("Canceled."),
    "suggest.canceling": _("Canceling…"),
    "suggest.chosen": _("{n} of {total} chosen"),
    "suggest.done": _("Done: {n} symbols suggested."),
    "suggest.earlierItem": _("{part} · {when} · {status} · {n} symbols"),
    "suggest.earlierItemNoN": _("{part} · {when} · {status}"),
    "suggest.failed": _("The clustering failed: {error}"),
    "suggest.noCaptures": _("Choose at least one capture."),
    "suggest.noneYet": _("None yet."),
    "suggest.progress": _("Clustering: {status} {pct} %"),
    "suggest.refused": _("Not started: {error}"),
    "symbol.code": _("Code"),
    "symbol.descriptionEn": _("Description (English)"),
    "symbol.descriptionJa": _("Description (Japanese)"),
    "symbol.exemplar": _("Exemplar"),
    "symbol.visibility": _("Visibility"),
    "symbol.loadError": _("Could not load the symbol: {error}"),
    "symbol.meta": _("{part} · {n} members · {owner} · {visibility}"),
    "symbol.noHistory": _("No history."),
    "symbol.noMembers": _("This symbol has no members you may see."),
    "symbol.notFound": _("This symbol does not exist or is private: sign in to see your own."),
    "symbol.nowPlaying": _("Member {i} of {n}: {what}"),
    "symbol.part": _("Body part"),
    "symbol.playMember": _("Play member {n} alone"),
    "symbol.playingOne": _("Playing alone (looped): {what}"),
    "symbol.saved": _("Saved."),
    "symbol.similar": _("Similar"),
    "symbol.updated": _("Last changed"),
    # cap-small: the meta line, visibility, formats, run labels, library cards
    "capture.meta": _("{format} · {fps} fps · {frames} frames · {duration}"),
    "visibility.private": _("private"),
    "visibility.internal": _("internal"),
    "visibility.public": _("public"),
    "source.hand": _("by hand"),
    "source.truth": _("truth file {name}"),
    "runs.label": _("{what} · {when} · {id}"),
    "card.primitives": _("Primitives"),
    "card.primitivesCount": _("{n} (current run)"),
    "card.noRun": _("no current run"),
    "card.latestRun": _("latest run: {method} {status}"),
    "card.poses": _("Poses across the take"),
    "library.sort": _("Sort by"),
    "upload.files": _("{n} files chosen"),
    "upload.batchItem": _("{name}: {status}"),
    "upload.batchDone": _("{ok} of {n} uploaded and segmented."),
    "upload.summary": _(
        "Read: {frames} frames at {fps} fps, {points} points, numbers in {units}, {up} up."
    ),
    "upload.warning": _("warning"),
    "upload.assumption": _("assumed"),
    # the capture's ingest report panel
    "report.format": _("Format"),
    "report.frames": _("Frames"),
    "report.framesValue": _("{frames} frames at {fps} fps"),
    "report.fileFps": _("(the file says {fps} fps)"),
    "report.units": _("Units"),
    "report.unitsValue": _("{units} (× {scale} to metres)"),
    "report.unitsAcclaim": _("the ASF's length {length}: a value is 1/{length} inch"),
    "report.up": _("Up axis"),
    "report.upSource.format": _("the format's convention"),
    "report.upSource.override": _("given at upload"),
    "report.upSource.parameter": _("stated in the file"),
    "report.upSource.assumed": _("assumed"),
    "report.rotations": _("Rotation orders"),
    "report.mixed": _("mixed"),
    "report.points": _("Points"),
    "report.unmapped": _("not mapped"),
    "report.missing": _("Missing samples"),
    "report.more": _("and {n} more"),
    # the capture's metadata panel
    "meta.saved": _("Metadata saved."),
    "meta.deleteConfirm": _("Delete this capture, its files and every run? This cannot be undone."),
    "meta.deleted": _("Deleted. Back to the library…"),
    "meta.none": _("—"),
    "meta.save": _("Save the metadata"),
    "meta.edit": _("Edit the metadata or delete the capture"),
    "meta.cancel": _("Cancel"),
    "meta.delete": _("Delete the capture"),
    "meta.unchanged": _("Nothing changed."),
    "field.title": _("Title"),
    "field.performer_name": _("Performer (original script)"),
    "field.performer_romanized": _("Performer (romanized)"),
    "field.piece": _("Piece"),
    "field.genre": _("Genre code"),
    "field.place": _("Place"),
    "field.capture_date": _("Capture date"),
    "field.capture_system": _("Capture system"),
    "field.licence": _("Licence"),
    "field.citation": _("Citation"),
    "field.tags": _("Tags (comma-separated)"),
    "field.visibility": _("Visibility"),
    "field.notes": _("Notes"),
    "field.owner": _("Owner"),
    "field.file": _("Original file"),
    "field.uploaded": _("Uploaded (UTC)"),
    # downloads
    "download.none": _("The shown run has no boundaries yet."),
    "download.aria": _("Download the shown run's {what} as {as}"),
    "download.boundaries": _("boundaries"),
    "download.primitives": _("primitives"),
    # plots
    "plot.speed": _("{point} speed"),
    "plot.stepSpeed": _("{point} step speed"),
    "plot.rotation": _("{point} rotation"),
    "plot.aria": _("{part}: speed, step speed, rotation"),
    "plot.noPlotly": _("The plotting library did not load; the curves cannot be drawn."),
    # generic
    "word.or": _(" or "),
    "error.network": _("The server did not answer (network error)."),
    "error.status": _("The server answered {status}."),
}


# Pieces of the readers' patterns: a token as the readers quote it (Python's repr), the
# extension of a motion or map file (any case; JavaScript has no inline flags), and the
# places (WHERE) a reader names in a refusal.
_QUOTED = r"""('[^']*'|"[^"]*")"""
_QUOTED_NC = r"""(?:'[^']*'|"[^"]*")"""
_READER_FILE = (
    r"\.(?:[bB][vV][hH]|[aA][mM][cC]|[aA][sS][fF]|[cC]3[dD]|[cC][sS][vV]|[jJ][sS][oO][nN])"
)
_READER_PLACE = (
    r"line \d+(?:,? column \d+|: fps)?|byte \d+|frame \d+|HIERARCHY|POINT(?::[A-Z_]+)?|header|data"
    r"|:units|:SAMPLES-PER-SECOND|fps|units|up_axis|markers|asf|time column \(its median step\)"
    rf"|marker map {_QUOTED_NC}(?:, point {_QUOTED_NC})?|point {_QUOTED_NC}|points|name|description"
    r"|reference|min_label_share"
)


# Texts the server sends in English (reasons from the core, API errors), matched by a
# regular expression (JavaScript syntax) and put into the active language by the page
# (frontend/src/i18n.js `serverText`): {1}, {2} are the groups; a group that is a body
# role ("head", "right_hand or left_hand") is translated with the role.* messages, and
# a group that is itself a server text is translated in turn.
SERVER_TEXTS: list[tuple[str, Any]] = [
    (
        r"^no joint or marker is mapped to (.+?): (.+)$",
        _("no joint or marker is mapped to {1}: {2}"),
    ),
    (r"^no joint or marker is mapped to (.+)$", _("no joint or marker is mapped to {1}")),
    (r"^the waist (.+) has no valid sample$", _("the waist {1} has no valid sample")),
    (r"^(.+) \((.+)\) has no valid sample$", _("{1} ({2}) has no valid sample")),
    (r"^no valid sample$", _("no valid sample")),
    (r"^fewer than 2 frames$", _("fewer than 2 frames")),
    (r"^the run has no boundaries for this part$", _("the run has no boundaries for this part")),
    (
        r"^(.+): the ELAN file links the media ('.+'), not this capture's file ('.+'): it may"
        r" be of another take$",
        _(
            "{1}: the ELAN file links the media {2}, not this capture's file {3}: it may be of another take"
        ),
    ),
    # how an inferred marker map read each label (buyofu.readers.marker_inference)
    (
        r"^named for no body part \(a prop or an unknown marker\)$",
        _("named for no body part (a prop or an unknown marker)"),
    ),
    (
        r"^on a limb segment \(('.+')\) that no part point uses$",
        _("on a limb segment ({1}) that no part point uses"),
    ),
    (
        r"^(\w+) marker: the label gives no side; a side is never guessed$",
        _("{1} marker: the label gives no side; a side is never guessed"),
    ),
    (
        r"^(\w+) marker: ('.+') names a position on the ('.+') markers \(another of them has a"
        r" position word and no side\), not a side; a side is never guessed$",
        _(
            "{1} marker: {2} names a position on the {3} markers (another of them has a position word and no side), not a side; a side is never guessed"
        ),
    ),
    (
        r"^body word ('.+') \((\w+); no side needed\)$",
        _("body word {1} ({2}; no side needed)"),
    ),
    (
        r"^body word ('.+') \((\w+)\), side ('.+') \((left|right)\); the hand point joins the"
        r" wrist and hand markers$",
        _("body word {1} ({2}), side {3} ({4}); the hand point joins the wrist and hand markers"),
    ),
    (
        r"^body word ('.+') \((\w+)\), side ('.+') \((left|right)\); no hand markers, so the"
        r" hand is the wrist$",
        _("body word {1} ({2}), side {3} ({4}); no hand markers, so the hand is the wrist"),
    ),
    (
        r"^body word ('.+') \((\w+)\), side ('.+') \((left|right)\)$",
        _("body word {1} ({2}), side {3} ({4})"),
    ),
    # the marker classes of an inferred map ("head" is a role word)
    (r"^hand$", _("hand")),
    (r"^wrist$", _("wrist")),
    (r"^elbow$", _("elbow")),
    (r"^shoulder$", _("shoulder")),
    (r"^toe$", _("toe")),
    (r"^heel$", _("heel")),
    (r"^ankle$", _("ankle")),
    (r"^knee$", _("knee")),
    (r"^pelvis$", _("pelvis")),
    (r"^trunk$", _("trunk")),
    (r"^left$", _("left")),
    (r"^right$", _("right")),
    # the notes of a part's result (buyofu.features, buyofu.segment): gaps, pieces, frames
    (r"^position$", _("position")),
    (r"^orientation$", _("orientation")),
    (
        r"^(.+?): (\d+) gap\(s\) in its (position|orientation) of at most (\S+) s bridged"
        r" \(boundaries there are listed in filled_boundaries\)$",
        _(
            "{1}: {2} gap(s) in its {3} of at most {4} s bridged (boundaries there are listed in filled_boundaries)"
        ),
    ),
    (
        r"^(.+?): (position|orientation) missing at the start (\S+) s \((\S+) to (\S+) s\):"
        r" not bridged, no boundary there$",
        _("{1}: {2} missing at the start for {3} s ({4} to {5} s): not bridged, no boundary there"),
    ),
    (
        r"^(.+?): (position|orientation) missing at the end (\S+) s \((\S+) to (\S+) s\):"
        r" not bridged, no boundary there$",
        _("{1}: {2} missing at the end for {3} s ({4} to {5} s): not bridged, no boundary there"),
    ),
    (
        r"^(.+?): (position|orientation) missing for (\S+) s \((\S+) to (\S+) s\):"
        r" not bridged, no boundary there$",
        _("{1}: {2} missing for {3} s ({4} to {5} s): not bridged, no boundary there"),
    ),
    (
        r"^(.+?): (\d+) one-frame spike\(s\) in its (position|orientation) \(out and back faster"
        r" than (\S+) m/s\) taken out and bridged, at (.+?) s$",
        _(
            "{1}: {2} one-frame spike(s) in its {3} (out and back faster than {4} m/s) taken out and bridged, at {5} s"
        ),
    ),
    (
        r"^(.+?): (\d+) glitch\(es\) of two or three frames in its position \(out and back"
        r" faster than (\S+) m/s\) taken out and bridged, at (.+?) s$",
        _(
            "{1}: {2} glitch(es) of two or three frames in its position (out and back faster than {3} m/s) taken out and bridged, at {4} s"
        ),
    ),
    (
        r"^(.+?): (\d+) one-frame spike\(s\) in its orientation \(turned out and back faster"
        r" than (\S+) rad/s\) taken out and bridged, at (.+?) s$",
        _(
            "{1}: {2} one-frame spike(s) in its orientation (turned out and back faster than {3} rad/s) taken out and bridged, at {4} s"
        ),
    ),
    (
        r"^the waist has no orientation: positions are relative to the waist origin only$",
        _("the waist has no orientation: positions are relative to the waist origin only"),
    ),
    (
        r"^no waist point: positions are taken in the world frame$",
        _("no waist point: positions are taken in the world frame"),
    ),
    (
        r"^(.+) has no orientation: no rotation feature \(case 4\)$",
        _("{1} has no orientation: no rotation feature (case 4)"),
    ),
    (
        r"^(\d+) stretch\(es\) between long gaps shorter than (\S+) s not segmented$",
        _("{1} stretch(es) between long gaps shorter than {2} s not segmented"),
    ),
    (
        r"^segmented in (\d+) piece\(s\) between gaps longer than max_gap_s; thresholds shown"
        r" are the longest piece's$",
        _(
            "segmented in {1} piece(s) between gaps longer than max_gap_s; thresholds shown are the longest piece's"
        ),
    ),
    (
        r"^the take is (\S+) s long, under (\S+) s: too short for the method to find more than"
        r" a few boundaries, if any$",
        _(
            "the take is {1} s long, under {2} s: too short for the method to find more than a few boundaries, if any"
        ),
    ),
    (
        r"^body frame auto: no waist point, world frame$",
        _("body frame auto: no waist point, world frame"),
    ),
    (
        r"^body frame auto: waist_origin \(the waist travels (\S+) m > (\S+) m\)$",
        _("body frame auto: waist_origin (the waist travels {1} m > {2} m)"),
    ),
    (
        r"^body frame auto: world \(the waist stays within (\S+) m\)$",
        _("body frame auto: world (the waist stays within {1} m)"),
    ),
    (
        r"^marker map '(.+)' has no (.+) point \(or none of its markers is in the file\); .*$",
        _(
            "the marker map '{1}' has no {2} point (or none of its markers is in the file): map the part's markers"
        ),
    ),
    (
        r"^(.+): the same bytes were uploaded before as capture (\S+)$",
        _("{1}: the same bytes were uploaded before as capture {2}"),
    ),
    (
        r"^(.+): an AMC motion file needs its ASF skeleton \(field 'asf'\)$",
        _("{1}: an AMC motion file needs its ASF skeleton (field 'asf')"),
    ),
    (
        r"^(.+): an ASF file is a skeleton only; upload the AMC motion file, with this ASF in"
        r" the field 'asf'$",
        _(
            "{1}: an ASF file is a skeleton only; upload the AMC motion file, with this ASF in the field 'asf'"
        ),
    ),
    (
        r"^(.+): (\d+) bytes is over the limit of (\d+) bytes$",
        _("{1}: {2} bytes is over the limit of {3} bytes"),
    ),
    (
        r"^(.+): unsupported file type (.+); expected one of (.+)$",
        _("{1}: unsupported file type {2}; expected one of {3}"),
    ),
    (r"^Authentication credentials were not provided\.$", _("Sign in first.")),
    (r"^You do not have permission to perform this action\.$", _("You may not do this.")),
    (r"^Not found\.?$", _("Not found.")),
    (r"^network error.*$", _("The server did not answer (network error).")),
    (r"^HTTP (\d+)$", _("The server answered {1}.")),
    # The readers' texts (buyofu.readers). A refusal is 'FILE: WHERE: MESSAGE' (WHERE may be
    # absent), translated by the two frames at the end; first the places (WHERE) ...
    (
        r"^line (\d+)$",
        _("line {1}"),
    ),
    (
        r"^line (\d+), column (\d+)$",
        _("line {1}, column {2}"),
    ),
    (
        r"^line (\d+) column (\d+)$",
        _("line {1} column {2}"),
    ),
    (
        r"^line (\d+): fps$",
        _("line {1}: fps"),
    ),
    (
        r"^byte (\d+)$",
        _("byte {1}"),
    ),
    (
        r"^frame (\d+)$",
        _("frame {1}"),
    ),
    (
        r"^header$",
        _("header"),
    ),
    (
        r"^data$",
        _("data"),
    ),
    (
        r"^time column \(its median step\)$",
        _("time column (its median step)"),
    ),
    (
        rf"^marker map {_QUOTED}, point {_QUOTED}$",
        _("marker map {1}, point {2}"),
    ),
    (
        rf"^marker map {_QUOTED}$",
        _("marker map {1}"),
    ),
    (
        rf"^point {_QUOTED}$",
        _("point {1}"),
    ),
    (
        r"^([^:]+) needs (\d+) numbers, got (\d+)$",
        _("{1} needs {2} numbers, got {3}"),
    ),
    (
        r"^fps must be a number, got (.+)$",
        _("fps must be a number, got {1}"),
    ),
    (
        r"^fps must be a positive number, got (.+)$",
        _("fps must be a positive number, got {1}"),
    ),
    (
        r"^(\S+) fps is outside the supported (\S+) to (\S+) frames per second$",
        _("{1} fps is outside the supported {2} to {3} frames per second"),
    ),
    (
        r"^unknown length unit (.+); expected one of m, cm, mm, in, ft$",
        _("unknown length unit {1}; expected one of m, cm, mm, in, ft"),
    ),
    (
        r"^expected genre-who-when-what-show-times: six non-empty fields separated by '-',"
        r" without spaces \(got (.+)\)$",
        _(
            "expected genre-who-when-what-show-times: six non-empty fields separated by '-', without spaces (got {1})"
        ),
    ),
    (
        r"^up axis must be Y or Z, got (.+); a downward axis is not supported$",
        _("up axis must be Y or Z, got {1}; a downward axis is not supported"),
    ),
    (
        r"^up axis must be Y or Z, got (.+)$",
        _("up axis must be Y or Z, got {1}"),
    ),
    (
        r"^cannot read file \((.+)\)$",
        _("cannot read file ({1})"),
    ),
    (
        r"^cannot read (ASF|AMC) file \((.+)\)$",
        _("cannot read {1} file ({2})"),
    ),
    (
        r"^a marker map applies to C3D files only; give none for this file$",
        _("a marker map applies to C3D files only; give none for this file"),
    ),
    (
        r"^too large to read$",
        _("too large to read"),
    ),
    # ... the BVH reader's messages, then its ingest report (assumptions and warnings) ...
    (
        r"^empty file; expected a BVH starting with HIERARCHY$",
        _("empty file; expected a BVH starting with HIERARCHY"),
    ),
    (
        r"^binary data: not a text file; expected a BVH$",
        _("binary data: not a text file; expected a BVH"),
    ),
    (
        r"^not a text file; expected a BVH starting with HIERARCHY$",
        _("not a text file; expected a BVH starting with HIERARCHY"),
    ),
    (
        r"^expected HIERARCHY, got (.+)$",
        _("expected HIERARCHY, got {1}"),
    ),
    (
        r"^'Frames: (\d+)' declared but the file holds (\d+) frames$",
        _("'Frames: {1}' declared but the file holds {2} frames"),
    ),
    (
        r"^frame (\d+) has (\d+) values; expected (\d+) channels$",
        _("frame {1} has {2} values; expected {3} channels"),
    ),
    (
        r"^frames have (\d+) values; the HIERARCHY declares (\d+) channels$",
        _("frames have {1} values; the HIERARCHY declares {2} channels"),
    ),
    (
        r"^value (\d+) of frame (\d+) is (.+); expected a finite number$",
        _("value {1} of frame {2} is {3}; expected a finite number"),
    ),
    (
        r"^value (\d+) of frame (\d+): expected a number, got (.+)$",
        _("value {1} of frame {2}: expected a number, got {3}"),
    ),
    (
        r"^(-?\d+) frames; a capture needs at least one$",
        _("{1} frames; a capture needs at least one"),
    ),
    (
        r"^Frame Time must be a positive number of seconds from (\S+) to (\S+) \((\S+) to (\S+) frames per second\), got (.+)$",
        _(
            "Frame Time must be a positive number of seconds from {1} to {2} ({3} to {4} frames per second), got {5}"
        ),
    ),
    (
        r"^bad frame count (.+)$",
        _("bad frame count {1}"),
    ),
    (
        r"^no MOTION section$",
        _("no MOTION section"),
    ),
    (
        r"^expected 'Frames:' and 'Frame Time:', got (.+)$",
        _("expected 'Frames:' and 'Frame Time:', got {1}"),
    ),
    (
        r"^MOTION needs 'Frames:' and 'Frame Time:'$",
        _("MOTION needs 'Frames:' and 'Frame Time:'"),
    ),
    (
        r"^unknown channel (.+)$",
        _("unknown channel {1}"),
    ),
    (
        r"^CHANNELS declares (-?\d+) channels but names (\d+)$",
        _("CHANNELS declares {1} channels but names {2}"),
    ),
    (
        r"^a channel is listed twice$",
        _("a channel is listed twice"),
    ),
    (
        r"^CHANNELS needs a count$",
        _("CHANNELS needs a count"),
    ),
    (
        rf"^joint name {_QUOTED} is used twice \(first at line (\d+)\): joints are told apart by name$",
        _("joint name {1} is used twice (first at line {2}): joints are told apart by name"),
    ),
    (
        r"^HIERARCHY ends with (\d+) '\}' missing: the innermost block still open is the End"
        r" Site of ('.+') \(opened at line (\d+)\)$",
        _(
            "HIERARCHY ends with {1} '}' missing: the innermost block still open is the End Site of {2} (opened at line {3})"
        ),
    ),
    (
        r"^HIERARCHY ends with (\d+) '\}' missing: the innermost block still open is joint"
        r" ('.+') \(opened at line (\d+)\)$",
        _(
            "HIERARCHY ends with {1} '}' missing: the innermost block still open is joint {2} (opened at line {3})"
        ),
    ),
    (
        r"^unbalanced '\}'$",
        _("unbalanced '}'"),
    ),
    (
        r"^unexpected end of file in HIERARCHY$",
        _("unexpected end of file in HIERARCHY"),
    ),
    (
        r"^unexpected (.+) in HIERARCHY$",
        _("unexpected {1} in HIERARCHY"),
    ),
    (
        r"^HIERARCHY has no ROOT$",
        _("HIERARCHY has no ROOT"),
    ),
    (
        r"^JOINT outside any ROOT$",
        _("JOINT outside any ROOT"),
    ),
    (
        r"^ROOT inside another joint$",
        _("ROOT inside another joint"),
    ),
    (
        r"^End Site outside any joint$",
        _("End Site outside any joint"),
    ),
    (
        r"^'\{' without ROOT, JOINT or End Site$",
        _("'{' without ROOT, JOINT or End Site"),
    ),
    (
        r"^(OFFSET|CHANNELS) outside a joint$",
        _("{1} outside a joint"),
    ),
    (
        r"^no joint has CHANNELS$",
        _("no joint has CHANNELS"),
    ),
    (
        rf"^OFFSET of {_QUOTED} is beyond the float32 range \(3\.4e38\)$",
        _("OFFSET of {1} is beyond the float32 range (3.4e38)"),
    ),
    (
        rf"^frame (\d+): the position of {_QUOTED} is beyond the float32 range \(3\.4e38\); its offsets and position channels add up to more$",
        _(
            "frame {1}: the position of {2} is beyond the float32 range (3.4e38); its offsets and position channels add up to more"
        ),
    ),
    (
        r"^motion data unreadable \((.+)\)$",
        _("motion data unreadable ({1})"),
    ),
    (
        r"^BVH has no unit; the rest pose's largest extent, (\S+) along ([XYZ]), read as (\S+)$",
        _("BVH has no unit; the rest pose's largest extent, {1} along {2}, read as {3}"),
    ),
    (
        r"^BVH does not say which axis is up; Y up \(the BVH convention\)$",
        _("BVH does not say which axis is up; Y up (the BVH convention)"),
    ),
    (
        r"^the rest pose is (\S+) times longer along Z than along Y: if the file is Z up, give up_axis Z \(--up Z\)$",
        _(
            "the rest pose is {1} times longer along Z than along Y: if the file is Z up, give up_axis Z (--up Z)"
        ),
    ),
    (
        r"^(\d+) ROOTs \((.+)\): each is its own tree$",
        _("{1} ROOTs ({2}): each is its own tree"),
    ),
    (
        r"^fps (\S+) given; the file's (Frame Time|POINT:RATE) says (\S+)$",
        _("fps {1} given; the file's {2} says {3}"),
    ),
    (
        r"^the file holds (\d+) more frame after the (\d+) that 'Frames:' declares; they were not read$",
        _(
            "the file holds {1} more frame after the {2} that 'Frames:' declares; they were not read"
        ),
    ),
    (
        r"^the file holds (\d+) more frames after the (\d+) that 'Frames:' declares; they were not read$",
        _(
            "the file holds {1} more frames after the {2} that 'Frames:' declares; they were not read"
        ),
    ),
    (
        r"^the file holds (\d+) more line from line (\d+) on, after the (\d+) frames that 'Frames:' declares; they were not read$",
        _(
            "the file holds {1} more line from line {2} on, after the {3} frames that 'Frames:' declares; they were not read"
        ),
    ),
    (
        r"^the file holds (\d+) more lines from line (\d+) on, after the (\d+) frames that 'Frames:' declares; they were not read$",
        _(
            "the file holds {1} more lines from line {2} on, after the {3} frames that 'Frames:' declares; they were not read"
        ),
    ),
    # ... the C3D reader ...
    (
        r"^empty file; expected a C3D file$",
        _("empty file; expected a C3D file"),
    ),
    (
        r"^file is (\d+) bytes; a C3D file has a 512-byte header$",
        _("file is {1} bytes; a C3D file has a 512-byte header"),
    ),
    (
        r"^not a C3D file \(the header's key byte is not 0x50\)$",
        _("not a C3D file (the header's key byte is not 0x50)"),
    ),
    (
        r"^not a C3D file \(parameter section at block (-?\d+)\)$",
        _("not a C3D file (parameter section at block {1})"),
    ),
    (
        r"^not a C3D file \(unknown processor type (\d+); expected 84, 85 or 86\)$",
        _("not a C3D file (unknown processor type {1}; expected 84, 85 or 86)"),
    ),
    (
        r"^big-endian \(MIPS\) C3D files are not supported; convert the file to Intel format$",
        _("big-endian (MIPS) C3D files are not supported; convert the file to Intel format"),
    ),
    (
        r"^file is truncated before its parameter section$",
        _("file is truncated before its parameter section"),
    ),
    (
        r"^file is truncated inside its parameter section \((\d+) blocks of 512 bytes from byte (\d+); the file has (\d+) bytes\)$",
        _(
            "file is truncated inside its parameter section ({1} blocks of 512 bytes from byte {2}; the file has {3} bytes)"
        ),
    ),
    (
        r"^file is truncated: the header declares (\d+) frames \((\d+) bytes\) but the file has (\d+) bytes \(about (\d+) whole frames\)$",
        _(
            "file is truncated: the header declares {1} frames ({2} bytes) but the file has {3} bytes (about {4} whole frames)"
        ),
    ),
    (
        r"^file is truncated: the header declares (\d+) frames, the data hold (\d+)$",
        _("file is truncated: the header declares {1} frames, the data hold {2}"),
    ),
    (
        r"^the file has zero frames \(the header's frames run (-?\d+)\.\.(-?\d+)\)$",
        _("the file has zero frames (the header's frames run {1}..{2})"),
    ),
    (
        r"^the file has zero frames: no data after the parameter section \(the header declares (\d+)\)$",
        _(
            "the file has zero frames: no data after the parameter section (the header declares {1})"
        ),
    ),
    (
        r"^the file has zero frames$",
        _("the file has zero frames"),
    ),
    (
        r"^the file has no 3D markers$",
        _("the file has no 3D markers"),
    ),
    (
        r"^no valid frame rate in the file$",
        _("no valid frame rate in the file"),
    ),
    (
        r"^not a readable C3D file \((.+)\)$",
        _("not a readable C3D file ({1})"),
    ),
    (
        r"^unexpected point data shape (.+)$",
        _("unexpected point data shape {1}"),
    ),
    (
        r"^C3D parameter section has no blocks$",
        _("C3D parameter section has no blocks"),
    ),
    (
        r"^C3D parameter section is truncated$",
        _("C3D parameter section is truncated"),
    ),
    (
        r"^C3D parameter section does not end$",
        _("C3D parameter section does not end"),
    ),
    (
        r"^C3D parameter record runs past the end of file$",
        _("C3D parameter record runs past the end of file"),
    ),
    (
        rf"^C3D parameter {_QUOTED} is truncated$",
        _("C3D parameter {1} is truncated"),
    ),
    (
        rf"^C3D parameter record {_QUOTED} is truncated$",
        _("C3D parameter record {1} is truncated"),
    ),
    (
        rf"^C3D parameter {_QUOTED} has an invalid type (-?\d+)$",
        _("C3D parameter {1} has an invalid type {2}"),
    ),
    (
        rf"^C3D parameter {_QUOTED} has (\d+) dimensions \(at most 7\)$",
        _("C3D parameter {1} has {2} dimensions (at most 7)"),
    ),
    (
        rf"^C3D parameter {_QUOTED} is text without dimensions$",
        _("C3D parameter {1} is text without dimensions"),
    ),
    (
        rf"^C3D parameter record {_QUOTED} has an invalid description length$",
        _("C3D parameter record {1} has an invalid description length"),
    ),
    (
        rf"^C3D parameter record {_QUOTED} overlaps the next one$",
        _("C3D parameter record {1} overlaps the next one"),
    ),
    (
        r"^no POINT:UNITS; millimetres assumed \(the C3D convention\)$",
        _("no POINT:UNITS; millimetres assumed (the C3D convention)"),
    ),
    (
        r"^no POINT:Y_SCREEN; Z up assumed \(the C3D convention\)$",
        _("no POINT:Y_SCREEN; Z up assumed (the C3D convention)"),
    ),
    (
        r"^POINT:Y_SCREEN is (.+); only \+Y and \+Z are supported, so Z up is assumed \(give up_axis= to override\)$",
        _(
            "POINT:Y_SCREEN is {1}; only +Y and +Z are supported, so Z up is assumed (give up_axis= to override)"
        ),
    ),
    (
        r"^POINT:Y_SCREEN is (.+); only \+Y and \+Z are supported$",
        _("POINT:Y_SCREEN is {1}; only +Y and +Z are supported"),
    ),
    (
        r"^POINT:X_SCREEN is (.+) \(across the screen\), so ([YZ]) up$",
        _("POINT:X_SCREEN is {1} (across the screen), so {2} up"),
    ),
    (
        r"^units (.+) given; the file's POINT:UNITS says (.+)$",
        _("units {1} given; the file's POINT:UNITS says {2}"),
    ),
    (
        r"^marker map (.+) chosen from the shipped maps \((\d+%) of its labels present\)$",
        _("marker map {1} chosen from the shipped maps ({2} of its labels present)"),
    ),
    (
        r"^no shipped marker map fits; the map was inferred from the labels \((\d+) of (\d+) markers assigned, (\d+) unused\)$",
        _(
            "no shipped marker map fits; the map was inferred from the labels ({1} of {2} markers assigned, {3} unused)"
        ),
    ),
    (
        r"^frames where some markers of a point are missing use the others, offset as at the nearest frame with all of them$",
        _(
            "frames where some markers of a point are missing use the others, offset as at the nearest frame with all of them"
        ),
    ),
    (
        r"^no body-part marker map matched the labels and no label names a body part; every marker is its own point \(give a marker map to get body points\)$",
        _(
            "no body-part marker map matched the labels and no label names a body part; every marker is its own point (give a marker map to get body points)"
        ),
    ),
    (
        r"^points without any of their markers in the file: (.+)$",
        _("points without any of their markers in the file: {1}"),
    ),
    (
        r"^POINT:LABELS names (\d+) of (\d+) markers; others numbered$",
        _("POINT:LABELS names {1} of {2} markers; others numbered"),
    ),
    (
        rf"^marker (\d+): label {_QUOTED} repeats; named {_QUOTED}$",
        _("marker {1}: label {2} repeats; named {3}"),
    ),
    (
        r"^POINT:RATE absent or invalid; used the header rate (\S+)$",
        _("POINT:RATE absent or invalid; used the header rate {1}"),
    ),
    # ... marker maps, and why a part has no point when the map was inferred ...
    (
        rf"^label {_QUOTED} matches (.+); used {_QUOTED}$",
        _("label {1} matches {2}; used {3}"),
    ),
    (
        rf"^label {_QUOTED} matches several markers \((.+)\); give the full label$",
        _("label {1} matches several markers ({2}); give the full label"),
    ),
    (
        rf"^label {_QUOTED} is not in the file; available labels: (.+)$",
        _("label {1} is not in the file; available labels: {2}"),
    ),
    (
        r"^none of its labels is in the file \(the file's labels: (.+)\); give the map that fits the file, or none to have one chosen or inferred$",
        _(
            "none of its labels is in the file (the file's labels: {1}); give the map that fits the file, or none to have one chosen or inferred"
        ),
    ),
    (
        r"^invalid JSON in marker map: (.+)$",
        _("invalid JSON in marker map: {1}"),
    ),
    (
        r"^a marker map is a JSON object with a 'points' object$",
        _("a marker map is a JSON object with a 'points' object"),
    ),
    (
        r"^expected a non-empty object of point name -> list of labels$",
        _("expected a non-empty object of point name -> list of labels"),
    ),
    (
        r"^expected a non-empty list of marker labels \(strings\)$",
        _("expected a non-empty list of marker labels (strings)"),
    ),
    (
        rf"^label {_QUOTED} is listed twice$",
        _("label {1} is listed twice"),
    ),
    (
        rf"^point {_QUOTED} is listed twice$",
        _("point {1} is listed twice"),
    ),
    (
        r"^must be a number in \(0, 1\]$",
        _("must be a number in (0, 1]"),
    ),
    (
        r"^'name' must be a non-empty string$",
        _("'name' must be a non-empty string"),
    ),
    (
        r"^'(description|reference)' must be a string$",
        _("'{1}' must be a string"),
    ),
    (
        r"^point names must be non-empty strings$",
        _("point names must be non-empty strings"),
    ),
    (
        r"^marker map not found \(give a JSON file or one of the shipped maps: (.+)\)$",
        _("marker map not found (give a JSON file or one of the shipped maps: {1})"),
    ),
    (
        r"^cannot read marker map \((.+)\)$",
        _("cannot read marker map ({1})"),
    ),
    (
        r"^marker map is not UTF-8 text$",
        _("marker map is not UTF-8 text"),
    ),
    (
        r"^a marker map is UTF-8 JSON text$",
        _("a marker map is UTF-8 JSON text"),
    ),
    (
        r"^marker map nests too deeply; expected an object of point -> labels$",
        _("marker map nests too deeply; expected an object of point -> labels"),
    ),
    (
        r"^no marker label names (.+?); (name the part's markers in a marker map .*)$",
        _("no marker label names {1}; {2}"),
    ),
    (
        r"^the labels give no side for the markers (.+), and a side is never guessed;"
        r" (name the part's markers in a marker map .*)$",
        _("the labels give no side for the markers {1}, and a side is never guessed; {2}"),
    ),
    (
        r"^name the part's markers in a marker map \(a JSON file given with `buyofu segment"
        r" --markers`, or the marker map field of the upload\)$",
        _(
            "name the part's markers in a marker map (a JSON file given with `buyofu segment --markers`, or the marker map field of the upload)"
        ),
    ),
    (
        r"^a head or forehead marker$",
        _("a head or forehead marker"),
    ),
    (
        r"^a trunk marker \(sternum, breastbone, clavicle, chest, back, C7, T10\)$",
        _("a trunk marker (sternum, breastbone, clavicle, chest, back, C7, T10)"),
    ),
    (
        r"^a right hand, finger or wrist marker$",
        _("a right hand, finger or wrist marker"),
    ),
    (
        r"^a left hand, finger or wrist marker$",
        _("a left hand, finger or wrist marker"),
    ),
    (
        r"^an ankle, heel or toe marker with its side$",
        _("an ankle, heel or toe marker with its side"),
    ),
    # ... six-DOF sensor CSV ...
    (
        r"^empty file; expected a sensor CSV \(see sensor_csv\.md\)$",
        _("empty file; expected a sensor CSV (see sensor_csv.md)"),
    ),
    (
        r"^no header row; expected a line of column names such as (.+)$",
        _("no header row; expected a line of column names such as {1}"),
    ),
    (
        r"^no header row: this line holds numbers; the first non-comment line must name the columns \(frame,head\.x,head\.y,head\.z,\.\.\.\)$",
        _(
            "no header row: this line holds numbers; the first non-comment line must name the columns (frame,head.x,head.y,head.z,...)"
        ),
    ),
    (
        r"^columns are separated by tabs; use commas$",
        _("columns are separated by tabs; use commas"),
    ),
    (
        r"^columns are separated by semicolons; use commas$",
        _("columns are separated by semicolons; use commas"),
    ),
    (
        rf"^column {_QUOTED}: expected 'frame', 'time' or '<sensor>\.<axis>' with axis x, y, z, rx, ry or rz$",
        _(
            "column {1}: expected 'frame', 'time' or '<sensor>.<axis>' with axis x, y, z, rx, ry or rz"
        ),
    ),
    (
        rf"^column {_QUOTED}: expected '<sensor>\.<axis>' with axis x, y, z, rx, ry or rz$",
        _("column {1}: expected '<sensor>.<axis>' with axis x, y, z, rx, ry or rz"),
    ),
    (
        rf"^column {_QUOTED} repeats column (\d+)$",
        _("column {1} repeats column {2}"),
    ),
    (
        r"^empty column name$",
        _("empty column name"),
    ),
    (
        r"^no sensor columns; expected '<sensor>\.x,<sensor>\.y,<sensor>\.z'$",
        _("no sensor columns; expected '<sensor>.x,<sensor>.y,<sensor>.z'"),
    ),
    (
        rf"^sensor {_QUOTED} lacks column\(s\) (.+)$",
        _("sensor {1} lacks column(s) {2}"),
    ),
    (
        rf"^sensor {_QUOTED} has (.+) but not (.+); give all three angles or none$",
        _("sensor {1} has {2} but not {3}; give all three angles or none"),
    ),
    (
        r"^no data rows after the header row$",
        _("no data rows after the header row"),
    ),
    (
        r"^row has (\d+) values; the header names (\d+) columns$",
        _("row has {1} values; the header names {2} columns"),
    ),
    (
        r"^rows have (\d+) values; the header names (\d+) columns$",
        _("rows have {1} values; the header names {2} columns"),
    ),
    (
        r"^a value under an unnamed column$",
        _("a value under an unnamed column"),
    ),
    (
        r"^data unreadable \((.+)\)$",
        _("data unreadable ({1})"),
    ),
    (
        r"^not UTF-8 text \(byte (\d+)\)$",
        _("not UTF-8 text (byte {1})"),
    ),
    (
        rf"^header key {_QUOTED} given twice$",
        _("header key {1} given twice"),
    ),
    (
        r"^angle: expected deg or rad, got (.+)$",
        _("angle: expected deg or rad, got {1}"),
    ),
    (
        r"^euler_order: expected a permutation of XYZ \(upper case: intrinsic, lower case: extrinsic\), got (.+)$",
        _(
            "euler_order: expected a permutation of XYZ (upper case: intrinsic, lower case: extrinsic), got {1}"
        ),
    ),
    (
        r"^up: expected Y or Z, got (.+)$",
        _("up: expected Y or Z, got {1}"),
    ),
    (
        r"^frame: expected a whole number$",
        _("frame: expected a whole number"),
    ),
    (
        r"^frame numbers must increase; (\S+) is followed by (\S+)$",
        _("frame numbers must increase; {1} is followed by {2}"),
    ),
    (
        r"^frame numbers jump from (\S+) to (\S+); too large a gap to fill$",
        _("frame numbers jump from {1} to {2}; too large a gap to fill"),
    ),
    (
        r"^time: a time is required on every row$",
        _("time: a time is required on every row"),
    ),
    (
        r"^time must increase; (\S+) is followed by (\S+)$",
        _("time must increase; {1} is followed by {2}"),
    ),
    (
        r"^no frame rate: add a '# fps: 30' line before the header row, or a 'time' column$",
        _("no frame rate: add a '# fps: 30' line before the header row, or a 'time' column"),
    ),
    (
        r"^no frame rate: add a '# fps: 30' line before the header row, or a 'time' column with at least two rows$",
        _(
            "no frame rate: add a '# fps: 30' line before the header row, or a 'time' column with at least two rows"
        ),
    ),
    (
        rf"^no frame rate: add a '# fps: 30' line before the header row, or a 'time' column \(the header's {_QUOTED} is not known; did you mean 'fps'\?\)$",
        _(
            "no frame rate: add a '# fps: 30' line before the header row, or a 'time' column (the header's {1} is not known; did you mean 'fps'?)"
        ),
    ),
    (
        rf"^no frame rate: add a '# fps: 30' line before the header row, or a 'time' column with at least two rows \(the header's {_QUOTED} is not known; did you mean 'fps'\?\)$",
        _(
            "no frame rate: add a '# fps: 30' line before the header row, or a 'time' column with at least two rows (the header's {1} is not known; did you mean 'fps'?)"
        ),
    ),
    (
        rf"^header key {_QUOTED} is not known; did you mean {_QUOTED}\?$",
        _("header key {1} is not known; did you mean {2}?"),
    ),
    (
        r"^no 'units' key; metres \(the format's default\)$",
        _("no 'units' key; metres (the format's default)"),
    ),
    (
        r"^no 'euler_order' key; XYZ \(intrinsic\) assumed, the format's default\. Ascension \(MotionStar, Flock of Birds\) and Polhemus angles are azimuth, elevation, roll: give 'euler_order: ZYX' with azimuth in rz, elevation in ry, roll in rx$",
        _(
            "no 'euler_order' key; XYZ (intrinsic) assumed, the format's default. Ascension (MotionStar, Flock of Birds) and Polhemus angles are azimuth, elevation, roll: give 'euler_order: ZYX' with azimuth in rz, elevation in ry, roll in rx"
        ),
    ),
    (
        r"^no 'up' key; Y up \(the format's default\)$",
        _("no 'up' key; Y up (the format's default)"),
    ),
    (
        r"^(\d+) frame\(s\) absent from the frame numbers; filled as missing samples$",
        _("{1} frame(s) absent from the frame numbers; filled as missing samples"),
    ),
    (
        r"^time steps are irregular \(median (\S+) s, from (\S+) to (\S+) s\); frames are treated as evenly spaced$",
        _(
            "time steps are irregular (median {1} s, from {2} to {3} s); frames are treated as evenly spaced"
        ),
    ),
    (
        r"^fps (\S+) given \(overrides the header and the time column\)$",
        _("fps {1} given (overrides the header and the time column)"),
    ),
    (
        r"^the time column gives (\S+) fps, the header (\S+); used the header$",
        _("the time column gives {1} fps, the header {2}; used the header"),
    ),
    (
        r"^fps (\S+) from the time column \(median step\)$",
        _("fps {1} from the time column (median step)"),
    ),
    (
        r"^(\d+) position sample\(s\) had only some of x, y, z; counted as missing$",
        _("{1} position sample(s) had only some of x, y, z; counted as missing"),
    ),
    (
        r"^(\d+) orientation sample\(s\) had only some of rx, ry, rz; counted as missing$",
        _("{1} orientation sample(s) had only some of rx, ry, rz; counted as missing"),
    ),
    # ... ASF/AMC ...
    (
        r"^empty file; expected an ASF skeleton \(:bonedata \.\.\.\)$",
        _("empty file; expected an ASF skeleton (:bonedata ...)"),
    ),
    (
        r"^empty file; expected an AMC motion file$",
        _("empty file; expected an AMC motion file"),
    ),
    (
        r"^not a text file; expected an Acclaim (ASF|AMC) file$",
        _("not a text file; expected an Acclaim {1} file"),
    ),
    (
        r"^no frames; expected a frame number followed by one line per bone$",
        _("no frames; expected a frame number followed by one line per bone"),
    ),
    (
        rf"^unknown bone {_QUOTED}: not in the ASF skeleton (.+)$",
        _("unknown bone {1}: not in the ASF skeleton {2}"),
    ),
    (
        rf"^bone {_QUOTED} has (\d+) values; the ASF gives it (\d+) dof$",
        _("bone {1} has {2} values; the ASF gives it {3} dof"),
    ),
    (
        rf"^value (\d+) of bone {_QUOTED}: expected a number, got (.+)$",
        _("value {1} of bone {2}: expected a number, got {3}"),
    ),
    (
        rf"^value (\d+) of bone {_QUOTED} is (.+); expected a finite number$",
        _("value {1} of bone {2} is {3}; expected a finite number"),
    ),
    (
        rf"^frame (-?\d+) has no line for bone {_QUOTED}; expected one line per bone in every frame$",
        _("frame {1} has no line for bone {2}; expected one line per bone in every frame"),
    ),
    (
        rf"^frame (-?\d+) has no line for bone {_QUOTED} \(the file ends inside this frame\); expected one line per bone in every frame$",
        _(
            "frame {1} has no line for bone {2} (the file ends inside this frame); expected one line per bone in every frame"
        ),
    ),
    (
        rf"^frame (-?\d+) has no line for bone {_QUOTED}; a :FULLY-SPECIFIED file gives every bone with dof in every frame$",
        _(
            "frame {1} has no line for bone {2}; a :FULLY-SPECIFIED file gives every bone with dof in every frame"
        ),
    ),
    (
        rf"^bone {_QUOTED} appears twice in frame (-?\d+)$",
        _("bone {1} appears twice in frame {2}"),
    ),
    (
        r"^frame number (-?\d+) is given twice \(also at line (\d+)\); expected increasing numbers, each once$",
        _(
            "frame number {1} is given twice (also at line {2}); expected increasing numbers, each once"
        ),
    ),
    (
        r"^frame number (-?\d+) after (-?\d+); expected increasing numbers$",
        _("frame number {1} after {2}; expected increasing numbers"),
    ),
    (
        r"^frame numbers jump from (\S+) to (\S+); too large a gap to fill \(expected the frames of one take\)$",
        _(
            "frame numbers jump from {1} to {2}; too large a gap to fill (expected the frames of one take)"
        ),
    ),
    (
        r"^:SAMPLES-PER-SECOND must be positive$",
        _(":SAMPLES-PER-SECOND must be positive"),
    ),
    (
        rf"^values of bone {_QUOTED} before the first frame number$",
        _("values of bone {1} before the first frame number"),
    ),
    (
        r"^expected ':FULLY-SPECIFIED', ':DEGREES' or a frame number, got (.+)$",
        _("expected ':FULLY-SPECIFIED', ':DEGREES' or a frame number, got {1}"),
    ),
    (
        r"^expected a frame number alone on its line or a bone name, got (.+)$",
        _("expected a frame number alone on its line or a bone name, got {1}"),
    ),
    (
        rf"^bone {_QUOTED} has no dof in the ASF but has values$",
        _("bone {1} has no dof in the ASF but has values"),
    ),
    (
        rf"^values of {_QUOTED} unreadable$",
        _("values of {1} unreadable"),
    ),
    (
        rf"^the position of {_QUOTED} is beyond the float32 range \(3\.4e38\) in metres; the ASF lengths and the AMC translations add up to more$",
        _(
            "the position of {1} is beyond the float32 range (3.4e38) in metres; the ASF lengths and the AMC translations add up to more"
        ),
    ),
    (
        r"^bone block from line (\d+) has no 'end'$",
        _("bone block from line {1} has no 'end'"),
    ),
    (
        r"^expected an ASF keyword \(:version, :units, :root, :bonedata\), got (.+)$",
        _("expected an ASF keyword (:version, :units, :root, :bonedata), got {1}"),
    ),
    (
        r"^a :units line is 'NAME VALUE', got (.+)$",
        _("a :units line is 'NAME VALUE', got {1}"),
    ),
    (
        rf"^root order: unknown channel {_QUOTED}; expected TX TY TZ RX RY RZ$",
        _("root order: unknown channel {1}; expected TX TY TZ RX RY RZ"),
    ),
    (
        r"^root order lists a channel twice$",
        _("root order lists a channel twice"),
    ),
    (
        r"^root axis needs one axis order such as XYZ$",
        _("root axis needs one axis order such as XYZ"),
    ),
    (
        r"^([^:]+): expected an axis order such as XYZ, got (.+)$",
        _("{1}: expected an axis order such as XYZ, got {2}"),
    ),
    (
        r"^expected 'begin' of a bone, got (.+)$",
        _("expected 'begin' of a bone, got {1}"),
    ),
    (
        rf"^bone name {_QUOTED} used twice$",
        _("bone name {1} used twice"),
    ),
    (
        r"^expected 'begin' in :hierarchy, got (.+)$",
        _("expected 'begin' in :hierarchy, got {1}"),
    ),
    (
        r"^a :hierarchy line is 'PARENT CHILD \[CHILD \.\.\.\]'$",
        _("a :hierarchy line is 'PARENT CHILD [CHILD ...]'"),
    ),
    (
        r"^unexpected (.+) after :hierarchy 'end'$",
        _("unexpected {1} after :hierarchy 'end'"),
    ),
    (
        r"^:hierarchy block has no 'end'$",
        _(":hierarchy block has no 'end'"),
    ),
    (
        r"^no :bonedata section; expected an ASF skeleton with :bonedata$",
        _("no :bonedata section; expected an ASF skeleton with :bonedata"),
    ),
    (
        r"^:bonedata holds no bones$",
        _(":bonedata holds no bones"),
    ),
    (
        r"^no :root section; expected ':root' with its order$",
        _("no :root section; expected ':root' with its order"),
    ),
    (
        r"^no :hierarchy section; expected the bone tree$",
        _("no :hierarchy section; expected the bone tree"),
    ),
    (
        r"^length must be a positive multiplier$",
        _("length must be a positive multiplier"),
    ),
    (
        r"^angle must be deg or rad, got (.+)$",
        _("angle must be deg or rad, got {1}"),
    ),
    (
        r"^bone name must be one word$",
        _("bone name must be one word"),
    ),
    (
        r"^axis needs 3 angles and an axis order, e\.g\. '0 0 20 XYZ'$",
        _("axis needs 3 angles and an axis order, e.g. '0 0 20 XYZ'"),
    ),
    (
        rf"^unknown dof {_QUOTED}; expected some of rx ry rz tx ty tz l$",
        _("unknown dof {1}; expected some of rx ry rz tx ty tz l"),
    ),
    (
        r"^dof lists a degree of freedom twice$",
        _("dof lists a degree of freedom twice"),
    ),
    (
        rf"^bone block has no {_QUOTED}$",
        _("bone block has no {1}"),
    ),
    (
        rf"^bone {_QUOTED} has no 'axis'$",
        _("bone {1} has no 'axis'"),
    ),
    (
        rf"^:hierarchy names {_QUOTED}, which is not a bone in :bonedata$",
        _(":hierarchy names {1}, which is not a bone in :bonedata"),
    ),
    (
        rf"^bone {_QUOTED} has two parents \((.+)\)$",
        _("bone {1} has two parents ({2})"),
    ),
    (
        rf"^:hierarchy has a cycle through {_QUOTED}$",
        _(":hierarchy has a cycle through {1}"),
    ),
    (
        rf"^bone {_QUOTED} is not connected to root in :hierarchy$",
        _("bone {1} is not connected to root in :hierarchy"),
    ),
    (
        rf"^bone {_QUOTED} is not connected to root in :hierarchy \(nor are (\d+) more\)$",
        _("bone {1} is not connected to root in :hierarchy (nor are {2} more)"),
    ),
    (
        r"^an ASF skeleton applies to AMC files only; give none for this file$",
        _("an ASF skeleton applies to AMC files only; give none for this file"),
    ),
    (
        r"^ASF :units length (\S+) read as the Acclaim multiplier to inches: a value v is v / (\S+) inches \(scale to metres (\S+)\)$",
        _(
            "ASF :units length {1} read as the Acclaim multiplier to inches: a value v is v / {2} inches (scale to metres {3})"
        ),
    ),
    (
        r"^units=(.+) given: file values are (\S+) \(ASF :units length ignored\)$",
        _("units={1} given: file values are {2} (ASF :units length ignored)"),
    ),
    (
        r"^fps (\S+) given \(its :SAMPLES-PER-SECOND says (\S+)\)$",
        _("fps {1} given (its :SAMPLES-PER-SECOND says {2})"),
    ),
    (
        r"^fps (\S+) given \(AMC files store no frame rate\)$",
        _("fps {1} given (AMC files store no frame rate)"),
    ),
    (
        r"^the AMC file stores no frame rate: (\S+) fps assumed \(the CMU database's usual rate; some of its takes are 60 fps\): give the rate \(fps: --fps on the command line, the frame rate field on the upload page\) if the take was captured at another rate$",
        _(
            "the AMC file stores no frame rate: {1} fps assumed (the CMU database's usual rate; some of its takes are 60 fps): give the rate (fps: --fps on the command line, the frame rate field on the upload page) if the take was captured at another rate"
        ),
    ),
    (
        r"^rotations about fixed axes in the listed order \(dof, root order, axis\): XYZ is Rz Ry Rx, the BVH channel order Z Y X; bone rotation G = G_parent C M C\^-1$",
        _(
            "rotations about fixed axes in the listed order (dof, root order, axis): XYZ is Rz Ry Rx, the BVH channel order Z Y X; bone rotation G = G_parent C M C^-1"
        ),
    ),
    (
        r"^AMC has neither :DEGREES nor :RADIANS; the ASF angle unit \((\S+)\) is used$",
        _("AMC has neither :DEGREES nor :RADIANS; the ASF angle unit ({1}) is used"),
    ),
    (
        r"^AMC is not marked :FULLY-SPECIFIED; values read as absolute$",
        _("AMC is not marked :FULLY-SPECIFIED; values read as absolute"),
    ),
    (
        r"^AMC frames are numbered from (-?\d+); the motion's frame 0 is the first frame in the file$",
        _("AMC frames are numbered from {1}; the motion's frame 0 is the first frame in the file"),
    ),
    (
        r"^(\d+) frame\(s\) absent from the AMC frame numbers \((\d+) gap\(s\)\); every frame is placed at its number and the absent ones are missing samples$",
        _(
            "{1} frame(s) absent from the AMC frame numbers ({2} gap(s)); every frame is placed at its number and the absent ones are missing samples"
        ),
    ),
    (
        r"^ASF root has a non-zero pre-set position/orientation; applied as a fixed offset of the whole motion \(readers of the format disagree here\)$",
        _(
            "ASF root has a non-zero pre-set position/orientation; applied as a fixed offset of the whole motion (readers of the format disagree here)"
        ),
    ),
    (
        r"^the ASF declares no up axis; Y up \(the Acclaim/CMU convention\)$",
        _("the ASF declares no up axis; Y up (the Acclaim/CMU convention)"),
    ),
    (
        rf"^bone {_QUOTED} has no values in the AMC; held at 0$",
        _("bone {1} has no values in the AMC; held at 0"),
    ),
    (
        rf"^ASF line (\d+): section {_QUOTED} ignored$",
        _("ASF line {1}: section {2} ignored"),
    ),
    (
        rf"^ASF line (\d+): root key {_QUOTED} ignored$",
        _("ASF line {1}: root key {2} ignored"),
    ),
    (
        rf"^ASF line (\d+): bone key {_QUOTED} ignored$",
        _("ASF line {1}: bone key {2} ignored"),
    ),
    (
        r"^ASF :units gives no angle unit; degrees assumed$",
        _("ASF :units gives no angle unit; degrees assumed"),
    ),
    (
        rf"^bone {_QUOTED}: axis gives no order; XYZ assumed$",
        _("bone {1}: axis gives no order; XYZ assumed"),
    ),
    # ... and a number read by any reader (after the specific messages that contain these words).
    (
        r"^(:?[^:]+): expected a number, got (.+)$",
        _("{1}: expected a number, got {2}"),
    ),
    (
        r"^(:?[^:]+): expected a finite number, got (.+)$",
        _("{1}: expected a finite number, got {2}"),
    ),
    (
        r"^expected a positive number, got (.+)$",
        _("expected a positive number, got {1}"),
    ),
    (
        r"^expected a number, got (.+)$",
        _("expected a number, got {1}"),
    ),
    # Last: a reader's refusal whose message no pattern above knows keeps its English message
    # inside a Japanese frame (file, place); only motion and map files, so that no other
    # "X: Y" text of the server is caught.
    (
        rf"^([^:]+{_READER_FILE}): ({_READER_PLACE}): (.+)$",
        _("{1}: {2}: {3}"),
    ),
    (rf"^([^:]+{_READER_FILE}): (.+)$", _("{1}: {2}")),
]


def server_texts() -> list[list[str]]:
    """[pattern, template] pairs in the active language (embedded in every page)."""
    return [[pattern, str(template)] for pattern, template in SERVER_TEXTS]


def catalogue() -> dict[str, str]:
    """The catalogue in the active language."""
    return {key: str(value) for key, value in MESSAGES.items()}
