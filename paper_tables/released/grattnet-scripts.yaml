# What the authors' scripts at zsliu0304/GR-AttNet@16b3dde establish about their released training runs
# (checkpoints/*/train.log). Read by grasprepro.report.evidence.scripts: each script's sha256 must be the one pinned here,
# and each quoted line must be the script's line at that number, or `grasprepro import-log` stops naming the fact.
# This is the project's reading of the scripts, checked against them; no code is taken from them.
#
# The logs did not come from train.py as committed: it sets EPOCHS = 50 (the logs hold 100 epochs), saves
# epoch_XX_iou_Y.pth every epoch and best_iou.pth (the logs save best_iou_<accuracy>.pth into a dated folder), logs no
# status line in Chinese and converts no CSV; network.py builds kernels [3, 7] only (the logs are of five kernel
# combinations). So each fact below holds for the logged runs only as far as the edited script kept these lines:
# the audit says so beside every verdict that rests on one (grasprepro.report.audit.released).
repository: zsliu0304/GR-AttNet
commit: 16b3dde8f479e5911d644c9ea696086a81e70d5f
scripts:
  train.py: a3604f22337e153007aa45b5b2d622a4b2305c3f0db6a4c0020959bdb32b32cc
  network.py: c04c2c717e0aa7a5248275fcb989f7de1366b6d8eb1c12cc7d1e9125418e49fa
facts:
  - name: dataset
    value: cornell
    file: train.py
    lines:
      24: "ROOT_DATASET = 'D:/cornell'   # dataset root"
      116: '    Dataset = get_dataset("cornell")'
    says: "the Cornell dataset, through GR-ConvNet's dataset code (utils.data, not in this repository)"
  - name: split_mode
    value: ordered
    file: train.py
    lines:
      125: "    indices = list(range(dataset.length))"
      126: "    split   = int(np.floor(0.9 * dataset.length))"
      127: "    train_ids, val_ids = indices[:split], indices[split:]"
    says: "one cut of the dataset's own order: the first floor(0.9 N) images train, the rest validate (GR-ConvNet's loader sorts the pcd*cpos.txt files; ds_rotate=True rotates the list by the whole length, which leaves it as it was)"
  - name: folds
    value: 1
    file: train.py
    lines:
      126: "    split   = int(np.floor(0.9 * dataset.length))"
      127: "    train_ids, val_ids = indices[:split], indices[split:]"
    says: "a single training/validation cut; no fold loop anywhere in the script"
  - name: train_share
    value: 0.9
    file: train.py
    lines:
      126: "    split   = int(np.floor(0.9 * dataset.length))"
    says: "90% of the images train"
  - name: train_sampler
    value: "a random order of the training images each epoch, batches of 8"
    file: train.py
    lines:
      129: "    train_loader = DataLoader(dataset,"
      130: "                              batch_size=BATCH_SIZE,"
      131: "                              sampler=torch.utils.data.SubsetRandomSampler(train_ids),"
    says: "each epoch draws every training image once, in a new random order (SubsetRandomSampler), in batches of BATCH_SIZE"
  - name: val_sampler
    value: "every validation image once each epoch, one at a time, in a random order"
    file: train.py
    lines:
      133: "    val_loader   = DataLoader(dataset,"
      134: "                              batch_size=1,"
      135: "                              sampler=torch.utils.data.SubsetRandomSampler(val_ids),"
    says: "the same validation images every epoch (the order does not change the score), one per batch"
  - name: augmentation
    value: "random rotation and zoom on the one dataset both loaders draw from: validation images are augmented at random too"
    file: train.py
    lines:
      117: "    dataset = Dataset(ROOT_DATASET,"
      119: "                      ds_rotate=True,"
      120: "                      random_rotate=True,"
      121: "                      random_zoom=True,"
      129: "    train_loader = DataLoader(dataset,"
      133: "    val_loader   = DataLoader(dataset,"
    says: "both loaders read one dataset object made with random_rotate and random_zoom, so each epoch scores each validation image at a new random rotation (a multiple of 90 degrees) and zoom (U(0.5, 1.0)), as GR-ConvNet's dataset code draws them"
    rests_on: "GR-ConvNet's dataset code (utils/data/grasp_data.py), which the script imports and this repository does not hold"
  - name: protocol
    value: "public, validation images rotated and zoomed at random each epoch"
    file: train.py
    lines:
      96: "        is_match = evaluation.calculate_iou_match("
      98: "            loader.dataset.get_gtbb(didx, rot, zoom),"
      99: "            no_grasps=1, grasp_width=w_out, threshold=IOU_THR)"
    says: "GR-ConvNet's rectangle metric on the ground truth rotated and zoomed as the image was: the public protocol, on randomly augmented validation images"
  - name: checkpoint_kept
    value: "every epoch's weights, and the best-on-validation weights (saved when the validation accuracy exceeds the best so far)"
    file: train.py
    lines:
      157: "        ckpt_name = os.path.join(SAVE_DIR, f'epoch_{epoch:02d}_iou_{val_iou:.4f}.pth')"
      158: "        torch.save(network.state_dict(), ckpt_name)"
      159: "        if val_iou > best_iou:"
      162: "            torch.save(network.state_dict(), best_ckpt)"
    says: "the weights kept as the result are selected on the validation images, the same images that score them"
  - name: epochs_constant
    value: 50
    file: train.py
    lines:
      27: "EPOCHS       = 50"
      147: "    for epoch in range(1, EPOCHS + 1):"
    says: "the script as committed trains 50 epochs"
  - name: batch_size
    value: 8
    file: train.py
    lines:
      26: "BATCH_SIZE   = 8"
    says: "training batches of 8 images"
  - name: learning_rate
    value: 0.001
    file: train.py
    lines:
      28: "INIT_LR      = 1e-3"
      140: "    optimizer = optim.Adam(network.parameters(), lr=INIT_LR)"
    says: "Adam at a constant 1e-3 (no scheduler)"
  - name: input_size
    value: 224
    file: train.py
    lines:
      25: "OUTPUT_SIZE  = 224"
    says: "224 x 224 network input"
  - name: iou_threshold
    value: 0.25
    file: train.py
    lines:
      29: "IOU_THR      = 0.25"
    says: "a match needs an IoU above 0.25"
  - name: angle_limit
    value: 30
    file: train.py
    lines:
      96: "        is_match = evaluation.calculate_iou_match("
    says: "GR-ConvNet's calculate_iou_match, whose rectangle IoU is 0 when the angles differ by more than pi/6 (30 degrees)"
    rests_on: "GR-ConvNet's evaluation code (utils/dataset_processing), which the script imports and this repository does not hold"
  - name: grasps_scored
    value: 1
    file: train.py
    lines:
      99: "            no_grasps=1, grasp_width=w_out, threshold=IOU_THR)"
    says: "the single best predicted grasp is scored"
  - name: val_accuracy
    value: "validation images whose best grasp matches a ground-truth rectangle, over the validation images"
    file: train.py
    lines:
      101: "        n_correct += int(is_match)"
      102: "        n_total   += 1"
      105: "    iou      = n_correct / n_total if n_total else 0.0"
    says: "'Val IoU' is an accuracy, k of n images, not an IoU"
  - name: val_loss
    value: "the mean over the validation images of network.compute_loss"
    file: train.py
    lines:
      87: "        loss_dict = network.compute_loss(x, y)"
      88: "        val_loss += loss_dict['loss'].item()"
      104: "    avg_loss = val_loss / len(loader)"
    says: "'Val Loss' is the training loss on the validation images, one image per batch"
  - name: loss
    value: "the sum of four smooth-L1 losses (quality, cos 2θ, sin 2θ, width), not a mean squared error"
    file: network.py
    lines:
      63: "        losses = {k: F.smooth_l1_loss(pred, gt) for k, pred, gt in"
      69: "            'loss': sum(losses.values()),"
    says: "the loss the logs print (Train Loss, Val Loss) is a smooth-L1 sum; no mean squared error is computed"
  - name: variant
    value: released
    file: network.py
    lines:
      23: "        self.res1 = ResidualBlock(128, 128)"
      24: "        self.res2 = ResidualBlock(128, 128)"
      25: "        self.res3 = ResidualBlock(128, 128)"
      90: "        return F.relu(x + x_in)"
    says: "three residual blocks with a ReLU after the sum: the 'released' variant of grasprepro.models.spec"
    rests_on: "network.py builds the attention with kernels [3, 7] only (line 20) and leaves its body out, so the logged runs of other kernels used an edited copy, assumed otherwise the same"
  - name: width
    value: 1.0
    file: network.py
    lines:
      10: "        self.conv1 = nn.Conv2d(4, 32, kernel_size=9, stride=1, padding=4)"
      13: "        self.conv2 = nn.Conv2d(32, 64, kernel_size=4, stride=2, padding=1)"
      16: "        self.conv3 = nn.Conv2d(64, 128, kernel_size=4, stride=2, padding=1)"
    says: "32, 64 and 128 channels: the full width (multiplier 1)"
